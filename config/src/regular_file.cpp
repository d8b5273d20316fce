#include "kobito/config/regular_file.hpp"

#include <fmt/format.h>

#include <fstream>

namespace kobito {

Result<std::uintmax_t> CheckRegularFile(const std::filesystem::path& path,
                                        std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  const std::string where = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  switch (status.type()) {
    case fs::file_type::regular:
      break;
    case fs::file_type::not_found:
      return Fail(where, "no such file");
    case fs::file_type::directory:
      return Fail(where, "is a folder, not a file");
    case fs::file_type::none:  // status failed: a symlink loop, a name too long, no permission
      return Fail(where, fmt::format("cannot read: {}", ec.message()));
    default:
      return Fail(where, "is not a regular file (a FIFO, device or socket); give a file");
  }
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (ec) return Fail(where, fmt::format("cannot read: {}", ec.message()));
  if (bytes > max_bytes)
    return Fail(where, fmt::format("{} bytes is too large (at most {} MiB are read)", bytes,
                                   max_bytes >> 20));
  return bytes;
}

Result<std::string> ReadRegularFile(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  auto bytes = CheckRegularFile(path, max_bytes);
  if (!bytes) return std::unexpected(bytes.error());
  std::ifstream in(path, std::ios::binary);
  std::string text(*bytes, '\0');
  if (!in.read(text.data(), std::streamsize(text.size())) || in.peek() != EOF)
    return Fail(path.string(), "cannot read the file (did it change while being read?)");
  return text;
}

}  // namespace kobito
