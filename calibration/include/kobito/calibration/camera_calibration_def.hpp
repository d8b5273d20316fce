// The settings of camera calibration (config/default/calibration/camera_calibration.toml).
#pragma once

#include <cstdint>
#include <filesystem>

#include "kobito/calibration/camera_calibration.hpp"
#include "kobito/calibration/capture_guide.hpp"
#include "kobito/calibration/synthetic_board.hpp"
#include "kobito/config/error.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

struct SyntheticViewsDef {
  CameraModel camera;  // the truth the calibration should recover
  BoardLook look;
  std::uint32_t seed = 1;
  int views = 24;           // scripted board poses
  int frames_per_view = 2;  // identical poses in a row (fresh noise): the later ones are still
};

struct CameraCalibrationDef {
  double edge_margin_px =
      3;  // AprilGrid tags with a corner this close to the image border: dropped
  SolveSettings solve;
  CaptureSettings capture;
  SyntheticViewsDef synthetic;
};

// Reads camera_calibration.toml and the synthetic camera file it names (relative to it).
Result<CameraCalibrationDef> LoadCameraCalibrationDef(const std::filesystem::path& file);

}  // namespace kobito::calibration
