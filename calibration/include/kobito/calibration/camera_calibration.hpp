// Camera intrinsics from views of a calibration board: OpenCV's pinhole camera with radial-
// tangential distortion (k1, k2, p1, p2, k3), outlier views rejected, uncertainties reported, and
// the result as OpenCV FileStorage YAML (tracking::LoadCameraModel reads it back).
#pragma once

#include <array>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/calibration/board.hpp"
#include "kobito/config/camera_calibration_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

inline constexpr std::string_view kBoardFileWhere = "board file";

struct RejectedTag {
  int view = 0;  // index into the views given
  int id = 0;    // the tag's id - first_id (its index on the board)
  double rms_px = 0;
};

struct CameraCalibration {
  CameraModel camera;
  double rms_px = 0;                       // over all points of the used views
  std::vector<int> used_views;             // indices into the views given, in order
  std::vector<double> view_rms_px;         // per used view
  std::vector<int> rejected_views;         // outliers, in the order they were rejected
  std::vector<double> rejected_rms_px;     // their RMS error when rejected
  std::vector<RejectedTag> rejected_tags;  // AprilGrid tags dropped from views still used
  int points = 0;                          // board points in the used views
  // One standard deviation of fx, fy, cx, cy (px) and k1, k2, p1, p2, k3.
  std::array<double, 9> std_dev{};
};

// Calibrates from `views` (each a board of `kind` seen in one image of `width_px` x `height_px`):
// views with fewer than min_points are skipped; solve, then while the worst view is an outlier
// (relative to the median, or above max_view_rms_px) reject it and solve again, then drop the
// outlier tags (AprilGrid) and solve again, until nothing is rejected. Errors: fewer than
// min_views usable views (before or after rejection; the message says how many more are needed),
// a solve that does not converge, or a fit whose RMS error is above max_rms_px: an error at
// kBoardFileWhere (the caller names the board file there) that says what to check in it.
Result<CameraCalibration> CalibrateCamera(std::span<const BoardView> views, BoardKind kind,
                                          int width_px, int height_px,
                                          const SolveSettings& settings);

// The pose of the board (T_camera_board) that fits `view` best through `camera`, and the errors
// that remain: for checking a calibration on views it was not computed from, and for judging a
// view's distance and tilt while capturing.
struct BoardFit {
  Pose T_camera_board;
  double mean_px = 0;  // mean distance between the detected and the reprojected points
  double rms_px = 0;
};
Result<BoardFit> FitBoard(const CameraModel& camera, const BoardView& view);

// OpenCV FileStorage YAML: camera_matrix, distortion_coefficients, image_width, image_height,
// rms, date, board, and the per-view errors and standard deviations.
std::string CameraYaml(const CameraCalibration& result, const std::string& board,
                       const std::string& date);

}  // namespace kobito::calibration
