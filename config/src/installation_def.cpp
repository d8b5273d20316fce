#include "kobito/config/installation_def.hpp"

#include <cmath>
#include <cstdlib>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

// A path field: "~/..." is under $HOME; a relative path is under `base`, or without one under the
// folder of the file it is written in (the user's, or the default's for a field inherited).
std::filesystem::path PathField(TableReader& t, std::string_view key,
                                const std::optional<std::filesystem::path>& base = {}) {
  const std::string text = t.String(key);
  if (!t.ok()) return {};
  if (text.empty()) {
    t.Error(key, "must not be empty");
    return {};
  }
  if (text.starts_with("~/")) {
    const char* home = std::getenv("HOME");
    if (!home || !*home) {
      t.Error(key, "starts with ~/ but $HOME is not set");
      return {};
    }
    return std::filesystem::path(home) / text.substr(2);
  }
  const std::filesystem::path p(text);
  if (p.is_absolute()) return p;
  return base ? *base / p : t.Path(key);
}

}  // namespace

std::filesystem::path DefaultInstallationFile() { return DefaultDataDir() / "installation.toml"; }

Result<InstallationDef> LoadInstallationDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultInstallationFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  InstallationDef d;
  d.file = file;

  TableReader data = root.Table("data");
  d.data.folder = PathField(data, "folder");
  for (auto [key, path] : {std::pair{"world", &d.data.world},
                           {"kobito", &d.data.kobito},
                           {"animation", &d.data.animation},
                           {"scenarios", &d.data.scenarios},
                           {"tracking", &d.data.tracking},
                           {"synthetic", &d.data.synthetic},
                           {"visitor", &d.data.visitor},
                           {"window", &d.data.window},
                           {"prop_drive", &d.data.prop_drive}})
    *path = PathField(data, key, d.data.folder);

  TableReader camera = root.Table("camera");
  d.camera.device = camera.String("device");
  if (camera.ok() && d.camera.device.empty()) camera.Error("device", "must not be empty");
  const glm::dvec2 size = camera.Vec2("size_px");
  if (camera.ok() && !(size.x >= 16 && size.y >= 16 && size.x <= 16384 && size.y <= 16384 &&
                       size.x == std::floor(size.x) && size.y == std::floor(size.y)))
    camera.Error("size_px", "width and height must be whole numbers of pixels, 16..16384");
  d.camera.size_px = glm::ivec2(size);
  d.camera.size_where = camera.Where("size_px");
  d.camera.fps = camera.Number("fps", Between(1.0, 1000.0));

  TableReader log = root.Table("log");
  const std::filesystem::path folder = PathField(log, "folder");
  const std::string name = log.String("file");
  if (log.ok() && (name.empty() || name.find('/') != std::string::npos))
    log.Error("file", "must be a file name (no folder)");
  d.log.file = folder / name;
  d.log.max_file_bytes = std::int64_t(log.Number("max_file_mb", Between(0.001, 100000.0)) * 1e6);
  d.log.keep_files = log.Integer("keep_files", Between(0, 1000));
  const std::string level = log.Choice("level", {"debug", "info", "warn", "error"});
  d.log.level = level == "debug"   ? LogLevel::kDebug
                : level == "warn"  ? LogLevel::kWarn
                : level == "error" ? LogLevel::kError
                                   : LogLevel::kInfo;
  d.log.timing_every_s = log.Number("timing_every_s", Between(0.0, 24 * 3600.0));  // 0: never

  if (root.Has("calibration")) {
    TableReader calibration = root.Table("calibration");
    if (calibration.Has("file")) {
      d.calibration_file = PathField(calibration, "file");
      d.calibration_where = calibration.Where("file");
    }
  }
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
