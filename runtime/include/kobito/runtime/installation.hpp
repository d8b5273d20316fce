// What `kobito demo`, `kobito run` and `kobito replay` load from an installation config
// (installation.toml, docs/installation.md): the simulation's data, the tracking config and the
// site calibration, from the same files everywhere.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <optional>

#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/installation_def.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/tracking/tracking_config.hpp"
#include "kobito/tracking/v4l2_source.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

struct Installation {
  InstallationDef def;
  SimData sim;
  // The tracking config, with the site calibration's camera model and layouts when there is one.
  tracking::TrackingConfig tracking;
  // [calibration] file, validated for the installation's camera size and applied to `tracking`.
  std::optional<calibration::SiteCalibration> site;
  window::WindowSettings
      window;  // read here, so that a bad window.toml is refused like any data file

  glm::dvec2 table_top_m() const { return {sim.world.table_size_m.x, sim.world.table_size_m.z}; }
};

// Reads the config (empty: DefaultInstallationFile()) and the data files it names; the first
// error names file:line: field.
Result<Installation> LoadInstallation(const std::filesystem::path& config);

// Monitor, fullscreen and the display mapping of `display` (the site file's [display]) into
// `settings`, for KobitoWindow::Create. Without a site file leave the settings alone: the letterbox
// of window.toml.
void ApplyDisplay(const DisplayCalibration& display, window::WindowSettings& settings);

// The site's display latency (the blink test of kobito calibrate display); unset without a site
// file or a measurement.
std::optional<double> DisplayLatencyMs(const Installation& inst);

// The config's log: console and the rotating file. The file's path is logged first, then the site
// calibration in use and its warnings (stale, no camera identity recorded).
Result<Logger> OpenLog(const Installation& inst);

// The Kobito Window of the installation, filming through `camera` (the tracking's, or a tag
// track's recorded one), with the debug overlay's collision hulls.
Result<window::KobitoWindow> OpenInstallationWindow(const Installation& inst,
                                                    const CameraModel& camera,
                                                    window::Presentation presentation);

// Whether the live camera is the one the site file calibrated (no site file: any camera is).
Result<void> CheckLiveCamera(const Installation& inst, const tracking::V4l2Identity& live);

}  // namespace kobito::runtime
