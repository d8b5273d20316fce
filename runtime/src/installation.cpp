#include "kobito/runtime/installation.hpp"

#include <fmt/format.h>

#include "kobito/config/reader.hpp"
#include "kobito/config/regular_file.hpp"

namespace kobito::runtime {
namespace {

Result<calibration::SiteCalibration> LoadSite(const InstallationDef& def,
                                              tracking::TrackingConfig& tracking) {
  const std::filesystem::path& file = *def.calibration_file;
  // The site file's own errors name it; a file that is not there is named by the config's line.
  if (auto checked = CheckRegularFile(file, kMaxTomlBytes); !checked)
    return Fail(def.calibration_where, checked.error().message());
  calibration::SiteExpectations expect;  // the live camera's identity is kobito run's to check
  expect.camera_size_px = def.camera.size_px;
  auto site = calibration::LoadSiteCalibration(file, expect);
  if (!site) return std::unexpected(site.error());
  if (auto applied = calibration::ApplyTo(*site, tracking); !applied)
    return std::unexpected(applied.error());
  return site;
}

}  // namespace

Result<Installation> LoadInstallation(const std::filesystem::path& config) {
  auto def = LoadInstallationDef(config.empty() ? DefaultInstallationFile() : config);
  if (!def) return std::unexpected(def.error());
  auto sim = LoadSimData(def->data);
  if (!sim) return std::unexpected(sim.error());
  auto tracking = tracking::LoadTrackingConfig(def->data.tracking, sim->world.can_size_m);
  if (!tracking) return std::unexpected(tracking.error());
  std::optional<calibration::SiteCalibration> site;
  if (def->calibration_file) {
    auto loaded = LoadSite(*def, *tracking);
    if (!loaded) return std::unexpected(loaded.error());
    site = std::move(*loaded);
  }
  auto window = window::LoadWindowSettings(def->data.window);
  if (!window) return std::unexpected(window.error());
  // The site's display calibration says how this site's screen shows the image; it overrides
  // window.toml's monitor and fullscreen.
  if (site) ApplyDisplay(site->display, *window);
  return Installation{std::move(*def), std::move(*sim), std::move(*tracking), std::move(site),
                      std::move(*window)};
}

std::optional<double> DisplayLatencyMs(const Installation& inst) {
  return inst.site ? inst.site->display.latency_ms : std::nullopt;
}

Result<Logger> OpenLog(const Installation& inst) {
  const InstallationDef& def = inst.def;
  auto log = Logger::Open(def.log);
  if (!log) return std::unexpected(log.error());
  log->Info("log: {} (config {})", def.log.file.string(), def.file.string());
  if (inst.site) {
    const calibration::SiteCalibration& s = *inst.site;
    log->Info("site calibration {}: {}, camera '{}', intrinsics {}", s.file.string(), s.site,
              s.camera_identity.card, s.intrinsics_source);
    for (const std::string& warning : s.warnings) log->Warn("{}", warning);
  }
  return log;
}

Result<window::KobitoWindow> OpenInstallationWindow(const Installation& inst,
                                                    const CameraModel& camera,
                                                    window::Presentation presentation) {
  auto window = window::KobitoWindow::Create(inst.window, camera, inst.sim.animation.model,
                                             inst.table_top_m(), presentation);
  if (!window) return std::unexpected(window.error());
  window->SetCollisionShapes(inst.sim.character);  // the debug overlay's hull layer
  return window;
}

Result<void> CheckLiveCamera(const Installation& inst, const tracking::V4l2Identity& live) {
  if (!inst.site) return {};
  return calibration::CheckCameraIdentity(*inst.site, {.card = live.card, .serial = live.serial});
}

void ApplyDisplay(const DisplayCalibration& d, window::WindowSettings& settings) {
  settings.monitor = d.monitor;
  settings.fullscreen = d.fullscreen;
  settings.display = d.mapping;
}

}  // namespace kobito::runtime
