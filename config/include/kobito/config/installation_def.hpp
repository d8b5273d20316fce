// The installation config (config/default/installation.toml, docs/installation.md): every data
// file, the camera device, the log. `kobito run`, `kobito demo` and `kobito replay` read it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <optional>
#include <string>

#include "kobito/config/error.hpp"

namespace kobito {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

// The data files, as absolute or working-folder-relative paths (resolved on load).
struct DataFiles {
  std::filesystem::path folder{};
  std::filesystem::path world{}, kobito{}, animation{}, scenarios{}, tracking{}, synthetic{},
      visitor{}, window{}, prop_drive{};
};

struct CameraDeviceDef {
  std::string device;  // V4L2 device path, e.g. /dev/video0
  glm::ivec2 size_px{0};
  double fps = 0;          // asked of the camera
  std::string size_where;  // "file:line: camera.size_px", for a size the camera model lacks
};

struct LogDef {
  std::filesystem::path file;       // folder / file name, resolved
  std::int64_t max_file_bytes = 0;  // a file is rotated before it grows past this
  int keep_files = 0;               // rotated files kept (FILE.1 .. FILE.keep_files)
  LogLevel level = LogLevel::kInfo;
  double timing_every_s = 0;
};

struct InstallationDef {
  std::filesystem::path file;  // the config this was read from
  DataFiles data;
  CameraDeviceDef camera;
  LogDef log;
  // [calibration] file: a site calibration, read by the calibration loader; absent: none.
  std::optional<std::filesystem::path> calibration_file;
  std::string calibration_where;  // "file:line: calibration.file", for a file that is not there
};

// The embedded default: installation.toml of DefaultDataDir().
std::filesystem::path DefaultInstallationFile();

// Reads an installation config over DefaultInstallationFile() (a field the file leaves out is the
// default file's); errors name file:line: field (unknown fields are errors). Paths are resolved
// against the folder of the file naming them (the default's for a field inherited; the data files
// against data.folder) ("~/" against $HOME); they are not
// opened here, so a missing data file is reported by its own loader, naming it.
Result<InstallationDef> LoadInstallationDef(const std::filesystem::path& file);

}  // namespace kobito
