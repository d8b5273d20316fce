// The site calibration file (config/default/site_calibration.toml, docs/calibration.md, "The site
// calibration file"): everything measured at one installation. It describes one site and is read
// whole. The calibration module reads the intrinsics and layout files it names and holds it to
// the live camera and the date (kobito/calibration/site_calibration.hpp, LoadSiteCalibration).
#pragma once

#include <chrono>
#include <filesystem>
#include <glm/vec2.hpp>
#include <optional>
#include <string>

#include "kobito/config/display_mapping.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/tracking_def.hpp"
#include "kobito/config/types.hpp"

namespace kobito {

// Which physical camera: what V4L2 and USB report for it.
struct CameraIdentity {
  std::string card;    // V4L2 card name (VIDIOC_QUERYCAP, `v4l2-ctl --info`); "" if unknown
  std::string serial;  // USB serial number; "" if the camera has none or it is unknown
};

// Where and how the Kobito Window shows the camera image ([display]). Fields only: display
// calibration fills them.
struct DisplayCalibration {
  int monitor = 0;  // index of the connected monitor (0: the primary one), as in window.toml
  bool fullscreen = false;
  DisplayMapping mapping;            // what the window draws through (WindowSettings::display)
  std::optional<double> latency_ms;  // camera exposure to light on the screen; unmeasured
};

// Where the actuator's stage is on the table ([actuator]). Fields only: actuator calibration
// fills them.
struct ActuatorCalibration {
  Pose T_table_stage;
};

struct SiteCalibrationDef {
  std::filesystem::path file;
  std::string site;  // the installation's name, free text
  std::chrono::sys_days date{};
  std::string date_where;  // "file:line: date", for the messages about the age
  int max_age_days = 0;    // older is stale (a warning); 0: the age is not checked
  CameraIdentity camera_identity;
  std::string camera_identity_where;  // "file:line: camera.card", for the messages about it
  glm::ivec2 image_size_px{0};        // the mode calibrated
  std::string image_size_where;       // "file:line: camera.image_size_px"
  // The intrinsics: inline ([camera.intrinsics], camera.toml's fields) or the file that holds
  // them (intrinsics_file, relative to this file; not read here: it may be OpenCV YAML).
  std::optional<CameraModel> intrinsics;
  std::filesystem::path intrinsics_file;
  std::filesystem::path can_layout_file, table_layout_file;  // relative to this file; not read
  DisplayCalibration display;
  std::optional<ActuatorCalibration> actuator;
};

// The example and default: site_calibration.toml of DefaultDataDir().
std::filesystem::path DefaultSiteCalibrationFile();

// Reads a site file whole (every field required but [display] latency_ms, homography unless
// mapped by one, and [actuator]); errors name file:line: field: missing or malformed fields, a
// version other than 1, a date that is not one, intrinsics given both or neither ways.
Result<SiteCalibrationDef> LoadSiteCalibrationDef(const std::filesystem::path& file);

}  // namespace kobito
