// The settings of camera calibration (config/default/calibration/camera_calibration.toml,
// docs/calibration.md, "Camera intrinsics"): the solve, the border margin, live capture and the
// synthetic views of `--source synthetic`. A settings file: read over its embedded default. Its
// [synthetic] camera names the camera the synthetic views are seen through
// (calibration/synthetic_camera.toml); the calibration module reads it
// (kobito/calibration/camera_calibration.hpp, LoadCameraCalibrationSettings).
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>

#include "kobito/config/error.hpp"

namespace kobito {

struct SolveSettings {
  int min_views = 0;           // fewer usable views is an error
  int min_points = 0;          // a view with fewer board points is not used
  double outlier_ratio = 0;    // a view whose RMS error exceeds ratio x the median is rejected...
  double outlier_min_px = 0;   // ...if it also exceeds this (a sharp set has tiny medians)
  double max_view_rms_px = 0;  // a view above this is rejected whatever the median
  // AprilGrid: a tag whose corners' RMS error exceeds ratio x the median tag's (and min_px) is
  // dropped from its view.
  double tag_outlier_ratio = 0;
  double tag_outlier_min_px = 0;
  double max_rms_px = 0;  // a fit worse than this over all points is refused

  bool operator==(const SolveSettings&) const = default;
};

struct CaptureSettings {
  int grid_cols = 0, grid_rows = 0;  // image regions
  int points_per_region = 0;         // captured board points that make a region covered
  // Apparent size: the board's width as a fraction of the image width. Below `far_below` is far,
  // from `near_from` on near, mid-range between.
  double far_below = 0, near_from = 0;
  double frontal_deg = 0;    // a view within this of facing the camera is frontal
  double tilt_deg = 0;       // a view tilted at least this far fills that side's tilt
  double min_sharpness = 0;  // variance of the Laplacian over the board, grey levels^2
  double still_px = 0;       // largest mean motion of the board's points since the last frame
  double new_px = 0;         // smallest mean distance to every captured view's points
  int min_points = 0;        // a frame with fewer board points is not a view ([solve] min_points)
  int enough_views = 0;      // with everything covered, capture ends at this many views
  int flash_frames = 0;      // the guide window flashes a border this many frames on a capture

  bool operator==(const CaptureSettings&) const = default;
};

// How a synthetic view of the board looks.
struct BoardLook {
  double paper_grey = 0, ink_grey = 0, background_grey = 0;  // 0..255
  glm::dvec2 blur_sigma_px{0.0};  // Gaussian blur, drawn per image in [min, max]
  double noise_sigma = 0;         // grey levels
  double exposure_jitter = 0;     // brightness varies by up to this fraction

  bool operator==(const BoardLook&) const = default;
};

struct SyntheticViewsDef {
  // The camera the views are seen through, the truth the calibration should recover (a camera
  // file, resolved against the file naming it).
  std::filesystem::path camera_file;
  BoardLook look;
  std::uint32_t seed = 0;
  int views = 0;            // scripted board poses
  int frames_per_view = 0;  // identical poses in a row (fresh noise): the later ones are still

  bool operator==(const SyntheticViewsDef&) const = default;
};

struct CameraCalibrationDef {
  double edge_margin_px =
      0;  // AprilGrid tags with a corner this close to the image border: dropped
  SolveSettings solve;
  CaptureSettings capture;
  SyntheticViewsDef synthetic;

  bool operator==(const CameraCalibrationDef&) const = default;
};

// The embedded default: calibration/camera_calibration.toml of DefaultDataDir().
std::filesystem::path DefaultCameraCalibrationFile();

// Reads `file` over DefaultCameraCalibrationFile() (a field the file leaves out is the default
// file's); errors name file:line: field. The camera file it names is not read here.
Result<CameraCalibrationDef> LoadCameraCalibrationDef(const std::filesystem::path& file);

}  // namespace kobito
