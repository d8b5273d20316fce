#include "kobito/runtime/partial_file.hpp"

#include <fmt/format.h>

#include <utility>

namespace kobito::runtime {

PartialFile::PartialFile(std::filesystem::path target, std::string what)
    : target_(std::move(target)), partial_(target_.string() + ".partial"), what_(std::move(what)) {}

Result<PartialFile> PartialFile::Create(const std::filesystem::path& target,
                                        std::string_view what) {
  PartialFile f(target, std::string(what));
  f.out_.open(f.partial_, std::ios::binary | std::ios::trunc);
  if (!f.out_) return Fail(target.string(), fmt::format("cannot write {}", what));
  f.open_ = true;
  return f;
}

PartialFile::~PartialFile() {
  if (!open_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(partial_, ec);
}

PartialFile::PartialFile(PartialFile&& o) noexcept
    : target_(std::move(o.target_)),
      partial_(std::move(o.partial_)),
      what_(std::move(o.what_)),
      out_(std::move(o.out_)),
      open_(std::exchange(o.open_, false)) {}

Result<void> PartialFile::Commit() {
  open_ = false;
  out_.close();
  std::error_code ec;
  if (!out_) {
    std::filesystem::remove(partial_, ec);
    return Fail(partial_.string(), fmt::format("writing {} failed", what_));
  }
  std::filesystem::rename(partial_, target_, ec);
  if (ec) return Fail(target_.string(), fmt::format("cannot finish {}: {}", what_, ec.message()));
  return {};
}

Result<void> WriteFileAtomically(const std::filesystem::path& target, std::string_view text,
                                 std::string_view what) {
  auto file = PartialFile::Create(target, what);
  if (!file) return std::unexpected(file.error());
  file->stream() << text;
  return file->Commit();
}

}  // namespace kobito::runtime
