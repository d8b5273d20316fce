// The settings of actuator calibration (config/default/calibration/actuator_calibration.toml,
// docs/prop-drive.md, "Calibration"): the grid the stage carries the can to, how it moves and
// rests, what the camera averages, the fit. A settings file: read over its embedded default. The
// calibration module fits with them (kobito/calibration/actuator_calibration.hpp) and the rig
// drives with them (kobito/runtime/device_calibration/actuator_rig.hpp).
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>

#include "kobito/config/error.hpp"

namespace kobito {

// How FitStageTransform fits the stage->table transform ([fit]).
struct StageFitOptions {
  bool mirrored = false;  // also try a mirrored mount (stage upside down); the better fit wins
  bool scale = false;     // fit a uniform scale too (else the stage's metres are taken as true)
  double outlier_m = 0;   // a point off the fit by more than this did not follow the magnet
  int min_points = 0;     // inliers needed for a fit

  bool operator==(const StageFitOptions&) const = default;
};

struct ActuatorCalibrationDef {
  int grid_x = 0, grid_y = 0;        // grid points along stage x and y
  glm::dvec2 grid_half_size_m{0.0};  // about the workspace centre (clipped to it)
  double settle_s = 0;               // wait after the stage came to rest, for the can to settle
  double move_timeout_s = 0;         // the stage must reach a point within this
  double approach_m = 0;             // each point is reached from this far off, from both sides
  double rest_m = 0, rest_m_s = 0;   // at rest: this near the point and slower than this
  double step_s = 0;                 // the calibration's loop period (targets, telemetry)
  double connect_timeout_s = 0;      // the prop drive must answer within this
  int frames = 0;                    // camera frames averaged per point
  int max_missed_frames = 0;         // frames without the can before the point is given up
  double max_rms_m = 0;              // a worse fit is refused
  double stage_height_m = 0;         // the stage's plane on table y (not measured: the installer's)
  StageFitOptions fit;

  bool operator==(const ActuatorCalibrationDef&) const = default;
};

// The embedded default: calibration/actuator_calibration.toml of DefaultDataDir().
std::filesystem::path DefaultActuatorCalibrationFile();

// Reads `file` over DefaultActuatorCalibrationFile() (a field the file leaves out is the default
// file's); errors name file:line: field.
Result<ActuatorCalibrationDef> LoadActuatorCalibrationDef(const std::filesystem::path& file);

}  // namespace kobito
