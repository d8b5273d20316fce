// Reading a file a user named: only a regular file (symlinks followed) is read. A folder, a FIFO
// (opening one blocks until a writer comes), a device such as /dev/zero (it never ends), a socket,
// a symlink loop or a name the system refuses is an Error before anything opens it, and so is a
// file larger than the reader's cap.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "kobito/config/error.hpp"

namespace kobito {

// The size in bytes of `path` when it is a regular file of at most `max_bytes`; otherwise an
// Error whose where is the path and whose what says what it is instead.
Result<std::uintmax_t> CheckRegularFile(const std::filesystem::path& path,
                                        std::uintmax_t max_bytes);

// The whole content of a file that passes CheckRegularFile.
Result<std::string> ReadRegularFile(const std::filesystem::path& path, std::uintmax_t max_bytes);

}  // namespace kobito
