// Files that survive a power cut: what a rename put in place or a recorder appended is on the disk,
// not only in the page cache, once these return (fsync of the file, then of its folder, which holds
// the name). Errors name the path.
#pragma once

#include <filesystem>

#include "kobito/config/error.hpp"

namespace kobito {

// Writes the bytes and the size of the open file `fd` (named `path` in errors) to the disk.
Result<void> SyncFile(int fd, const std::filesystem::path& path);
// Writes the folder that holds `file` (the names in it: a new or renamed file) to the disk.
Result<void> SyncFolderOf(const std::filesystem::path& file);
// Puts the finished `partial` in place of `target`: its bytes to the disk, the rename, then the
// folder to the disk, so after a power cut `target` is either the old file or the whole new one.
Result<void> ReplaceDurably(const std::filesystem::path& partial,
                            const std::filesystem::path& target);

}  // namespace kobito
