#include "kobito/config/durable_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace kobito {
namespace {

// fsync of what `path` names, opened read-only (Linux writes a file's dirty pages whatever the
// descriptor's mode).
Result<void> SyncPath(const std::filesystem::path& path, int flags, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | flags);
  if (fd < 0)
    return Fail(path.string(), fmt::format("cannot open {}: {}", what, std::strerror(errno)));
  const int synced = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (synced != 0)
    return Fail(path.string(),
                fmt::format("cannot write {} to the disk: {}", what, std::strerror(error)));
  return {};
}

}  // namespace

Result<void> SyncFile(int fd, const std::filesystem::path& path) {
  if (::fdatasync(fd) != 0)
    return Fail(path.string(),
                fmt::format("cannot write the file to the disk: {}", std::strerror(errno)));
  return {};
}

Result<void> SyncFolderOf(const std::filesystem::path& file) {
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  return SyncPath(folder, O_DIRECTORY, "the folder");
}

Result<void> ReplaceDurably(const std::filesystem::path& partial,
                            const std::filesystem::path& target) {
  if (auto synced = SyncPath(partial, 0, "the file"); !synced) return synced;
  std::error_code ec;
  std::filesystem::rename(partial, target, ec);
  if (ec)
    return Fail(target.string(), fmt::format("cannot put the file in place: {}", ec.message()));
  return SyncFolderOf(target);
}

}  // namespace kobito
