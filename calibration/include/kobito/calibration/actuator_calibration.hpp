// Actuator calibration (docs/prop-drive.md, "Calibration"): the stage under the table carries the
// can on its magnet to a grid of points; the tracker sees where the can went; the fit here finds
// the stage->table transform T_table_stage from those pairs, rejecting points where the can did
// not follow the magnet, and the result goes into the site calibration file's [actuator] section.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <span>
#include <vector>

#include "kobito/config/actuator_calibration_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/stage_transform.hpp"
#include "kobito/config/types.hpp"

namespace kobito::calibration {

// One grid point: where the stage was and where the can was seen on the table top.
struct StagePoint {
  glm::dvec2 stage_m{0.0};     // stage frame x, y
  glm::dvec2 table_xz_m{0.0};  // table frame x, z
};

struct StageFit {
  StageTransform T_table_stage;
  double angle_rad = 0.0;  // stage x towards table z
  double scale = 1.0;
  bool mirrored = false;
  std::vector<double> residual_m;  // per point (outliers too), against the final fit
  std::vector<bool> inlier;        // per point
  int inliers = 0;
  double rms_m = 0.0;  // over the inliers
};

// Least squares (Umeyama in 2D) over the points, then drops the worst point while it is off by
// more than options.outlier_m, refitting each time. Fails with fewer than options.min_points
// points (left), or when the stage points do not span an area.
Result<StageFit> FitStageTransform(std::span<const StagePoint> points,
                                   const StageFitOptions& options);

// Writes `[actuator]` with p = [x, y, z] and q = [w, x, y, z] of T_table_stage into the TOML file
// `file` (SaveSiteSection: an existing file keeps everything but its old [actuator] table; a
// missing one gets just the table).
Result<void> SaveActuatorSection(const std::filesystem::path& file, const Pose& T_table_stage,
                                 std::string_view comment);

}  // namespace kobito::calibration
