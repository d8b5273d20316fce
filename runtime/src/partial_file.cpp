#include "kobito/runtime/partial_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <optional>
#include <streambuf>
#include <utility>

#include "kobito/config/durable_file.hpp"

namespace kobito::runtime {

// The stream's buffer: its bytes go to the file's end through the record file when it fills,
// and before a record or the commit. The first write that fails is kept for the commit.
struct PartialFile::Impl final : std::streambuf {
  explicit Impl(int fd_) : fd(fd_), file(fd_, 0), out(this) {
    setp(buffer.data(), buffer.data() + buffer.size());
  }
  ~Impl() override { ::close(fd); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool Flush() {
    const std::string_view pending(pbase(), size_t(pptr() - pbase()));
    setp(buffer.data(), buffer.data() + buffer.size());
    if (!failed && !pending.empty())
      if (auto written = file.Write(pending, name); !written) failed = written.error();
    return !failed;
  }
  int_type overflow(int_type c) override {
    if (!Flush()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) sputc(traits_type::to_char_type(c));
    return traits_type::not_eof(c);
  }
  int sync() override { return Flush() ? 0 : -1; }

  int fd;
  RecordFile file;
  std::string name;  // the .partial, in errors
  std::optional<Error> failed;
  std::array<char, 1 << 16> buffer{};
  std::ostream out;
};

PartialFile::PartialFile(std::filesystem::path target, std::string what)
    : target_(std::move(target)), partial_(target_.string() + ".partial"), what_(std::move(what)) {}

Result<PartialFile> PartialFile::Create(const std::filesystem::path& target,
                                        std::string_view what) {
  PartialFile f(target, std::string(what));
  const int fd = ::open(f.partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Fail(target.string(), fmt::format("cannot write {}", what));
  f.impl_ = std::make_unique<Impl>(fd);
  f.impl_->name = f.partial_.string();
  return f;
}

PartialFile::~PartialFile() {
  if (!impl_) return;
  impl_.reset();
  std::error_code ec;
  std::filesystem::remove(partial_, ec);
}

PartialFile::PartialFile(PartialFile&& o) noexcept = default;

std::ostream& PartialFile::stream() { return impl_->out; }

const RecordFile& PartialFile::records() const { return impl_ ? impl_->file : committed_; }

Result<void> PartialFile::Flush() {
  if (!impl_->Flush())
    return Fail(partial_.string(), fmt::format("cannot write {}: {}", what_, impl_->failed->what));
  return {};
}

Result<Appended> PartialFile::Append(std::string_view record, StampNs now_ns) {
  if (auto flushed = Flush(); !flushed) return std::unexpected(flushed.error());
  return impl_->file.Append(record, now_ns, impl_->name);
}

Result<void> PartialFile::Commit() {
  const bool flushed = impl_->Flush();
  const std::optional<Error> failed = impl_->failed;
  committed_ = impl_->file;
  impl_.reset();
  std::error_code ec;
  if (!flushed) {
    std::filesystem::remove(partial_, ec);
    return Fail(partial_.string(), fmt::format("writing {} failed: {}", what_, failed->what));
  }
  if (auto placed = ReplaceDurably(partial_, target_); !placed) {
    std::filesystem::remove(partial_, ec);
    return Fail(target_.string(), fmt::format("cannot finish {}: {}", what_, placed.error().what));
  }
  return {};
}

namespace {

// One output: its folder exists, it is no folder itself, and it is new unless `force`.
Result<void> CheckOutputFile(const OutputFile& out, bool force) {
  namespace fs = std::filesystem;
  const std::string where = fmt::format("{} {}", out.option, out.path.string());
  std::error_code ec;
  const fs::path folder = out.path.has_parent_path() ? out.path.parent_path() : ".";
  if (!fs::is_directory(folder, ec))
    return Fail(where, fmt::format("no folder {} to write into", folder.string()));
  if (fs::is_directory(out.path, ec)) return Fail(where, "is a folder; give a file name");
  if (!force && fs::exists(fs::symlink_status(out.path, ec)))
    return Fail(where, "already exists; use --force to replace it");
  return {};
}

}  // namespace

Result<void> CheckOutputFiles(std::span<const OutputFile> outputs, bool force) {
  namespace fs = std::filesystem;
  auto resolved = [](const fs::path& p) {  // symlinks and ".." resolved where they exist
    std::error_code ec;
    fs::path r = fs::weakly_canonical(p, ec);
    return ec ? p.lexically_normal() : r;
  };
  for (auto out = outputs.begin(); out != outputs.end(); ++out) {
    if (out->path.empty()) continue;
    if (auto ok = CheckOutputFile(*out, force); !ok) return ok;
    const fs::path file = resolved(out->path);
    for (auto earlier = outputs.begin(); earlier != out; ++earlier)
      if (!earlier->path.empty() && resolved(earlier->path) == file)
        return Fail(
            fmt::format("{} {}", out->option, out->path.string()),
            fmt::format("{} names the same file; give each output its own", earlier->option));
  }
  return {};
}

Result<void> CheckOutputFolder(std::string_view option, const std::filesystem::path& folder,
                               std::span<const std::string> names, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(folder, ec)) return {};  // created with nothing in it
  if (!fs::is_directory(folder, ec))
    return Fail(fmt::format("{} {}", option, folder.string()), "is a file; give a folder");
  for (const std::string& name : names) {  // in a subfolder yet to be created, nothing to refuse
    const fs::path file = folder / name;
    if (!fs::is_directory(file.parent_path(), ec)) continue;
    if (auto ok = CheckOutputFile({option, file}, force); !ok) return ok;
  }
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
