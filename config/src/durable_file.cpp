#include "kobito/config/durable_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <optional>
#include <streambuf>
#include <utility>

namespace kobito {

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
  Result<void> placed = flushed ? SyncFile(impl_->fd, partial_) : Result<void>{};
  committed_ = impl_->file;
  impl_.reset();  // closed
  if (flushed && placed) placed = RenameDurably(partial_, target_);
  if (flushed && placed) return {};
  std::error_code ec;
  std::filesystem::remove(partial_, ec);
  if (!flushed)
    return Fail(partial_.string(), fmt::format("writing {} failed: {}", what_, failed->what));
  return Fail(target_.string(), fmt::format("cannot finish {}: {}", what_, placed.error().what));
}

Result<void> WriteFileAtomically(const std::filesystem::path& target, std::string_view bytes,
                                 std::string_view what) {
  auto file = PartialFile::Create(target, what);
  if (!file) return std::unexpected(file.error());
  file->stream().write(bytes.data(), std::streamsize(bytes.size()));
  return file->Commit();
}

Result<void> SyncFile(int fd, const std::filesystem::path& path) {
  if (::fdatasync(fd) != 0)
    return Fail(path.string(),
                fmt::format("cannot write the file to the disk: {}", std::strerror(errno)));
  return {};
}

Result<void> SyncFolderOf(const std::filesystem::path& file) {
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    return Fail(folder.string(), fmt::format("cannot open the folder: {}", std::strerror(errno)));
  const int synced = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (synced != 0)
    return Fail(folder.string(),
                fmt::format("cannot write the folder to the disk: {}", std::strerror(error)));
  return {};
}

Result<void> RenameDurably(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code ec;
  std::filesystem::rename(from, to, ec);
  if (ec) return Fail(to.string(), fmt::format("cannot put the file in place: {}", ec.message()));
  return SyncFolderOf(to);
}

}  // namespace kobito
