// The layout calibration's bundle adjustment (Ceres): every frame's object pose and every tag's
// pose in the object frame, fitted to the detected corners; private to layout_calibration.cpp.
#pragma once

#include <array>
#include <vector>

#include "kobito/calibration/layout_calibration.hpp"

namespace kobito::calibration {

// One tag seen in one frame, with the start pose of the tag from its own corners.
struct Observation {
  int frame = 0;  // index into the capture
  int tag = 0;    // index into the nominal layout's tags
  const tracking::TagDetection* detection = nullptr;
  Pose T_camera_tag;  // single-tag PnP
};

// Angle-axis rotation and translation, the solver's parameters of a pose.
using PoseParams = std::array<double, 6>;
PoseParams ToParams(const Pose& T);
Pose FromParams(const PoseParams& x);

// Corner residuals (px) of one observation.
std::array<double, 4> CornerResiduals(const CameraModel& camera, const Pose& T_camera_object,
                                      const TagPlacement& tag, const Pose& T_object_tag,
                                      const tracking::TagDetection& det);
double Rms(const std::array<double, 4>& r);

struct Solved {
  std::vector<PoseParams> frames;  // by capture frame index (unused ones stay as they are)
  std::vector<PoseParams> tags;
};

// Bundle adjustment over the frames' and tags' poses, the reference tag held fixed.
Result<void> Solve(const LayoutProblem& problem, const std::vector<Observation>& obs,
                   const LayoutSolverSettings& settings, int reference, Solved& x);

}  // namespace kobito::calibration
