// The pose of one object (the table, the can) from the detections of the tags in its layout:
// one joint PnP over all visible corners, started from the best of the previous pose and the two
// solutions of each single tag, with the planar ambiguity resolved by priors.
#pragma once

#include <optional>
#include <span>

#include "kobito/config/types.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

struct ObjectPose {
  Pose T_camera_object;
  int tags = 0;            // tags of the layout that were used
  double err_px = 0;       // RMS reprojection error over their corners
  bool ambiguous = false;  // a second pose explained the corners nearly as well; priors chose
  bool resting = false;    // solved as resting on the table (level, at resting height)
};

struct PosePriors {
  std::optional<Pose> previous;        // last frame's T_camera_object, if the object was seen
  std::optional<Pose> T_camera_table;  // with resting_height_m: the object may rest on the table
  double resting_height_m = 0;         // height of the object's origin when it rests on a face
};

// nullopt when no tag of the layout was detected or the best pose's RMS error exceeds
// settings.max_err_px. Deterministic: the same inputs give the same bits.
std::optional<ObjectPose> SolveObjectPose(const CameraModel& camera, const TagLayout& layout,
                                          std::span<const TagDetection> detections,
                                          const PoseSettings& settings, const PosePriors& priors);

}  // namespace kobito::tracking
