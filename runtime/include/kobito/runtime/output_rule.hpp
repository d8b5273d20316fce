// The output rule of every command (README "Commands"): before any work, each output it will write
// is checked. The files themselves are written through a PartialFile
// (kobito/config/durable_file.hpp), a tag track by its writer (kobito/tracking/tag_track.hpp).
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"

namespace kobito::runtime {

// One file a command will write: the option that names it ("--out") and its path (empty: the
// option was not given).
struct OutputFile {
  std::string_view option;
  std::filesystem::path path;
};

// Checks before any work that every output can be written where the user asked: its folder
// exists, it is not itself a folder, no two options name the same file (the later would replace
// the earlier), and it does not exist yet unless `force` (an existing output is refused without
// --force; with it, it is replaced when the command commits it, a tag track at its first frame).
// Errors name the option and the path.
Result<void> CheckOutputFiles(std::span<const OutputFile> outputs, bool force);
// The same for the files `names` a command writes into `folder` (the folder `option` names,
// created if missing): each one that exists is refused unless `force`.
Result<void> CheckOutputFolder(std::string_view option, const std::filesystem::path& folder,
                               std::span<const std::string> names, bool force);

}  // namespace kobito::runtime
