// The per-frame tracking pipeline after detection: the camera's pose from the table's tags, the
// can's from its own, the prop state, and the regions to detect in on the next frame.
// Update() depends only on its arguments and earlier calls, so replaying recorded detections
// reproduces the live results bit for bit.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/object_pose.hpp"
#include "kobito/tracking/prop_filter.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

struct TrackOutput {
  StampNs stamp_ns = 0;
  std::int64_t frame = 0;
  int detections = 0;         // accepted detections of any layout
  bool full_frame = true;     // the detections came from a full-frame pass
  bool camera_known = false;  // a camera pose exists (this frame's or held)
  bool camera_held = false;   // static camera: the mean pose is held, re-checked on full frames
  Pose T_table_camera;        // the camera in the table frame
  std::optional<ObjectPose> table;           // this frame's measurement of T_camera_table, if any
  std::optional<ObjectPose> can;             // this frame's measurement of T_camera_can, if any
  std::optional<Pose> T_table_can_measured;  // the unfiltered can pose in the table frame
  PropState prop;                            // the filtered can for the simulation
};

// The plan for detecting in the next frame.
struct DetectionPlan {
  bool full_frame = true;
  std::vector<PixelRect> regions;  // when !full_frame
};

class Tracker {
 public:
  explicit Tracker(const TrackingConfig& def);

  // One frame's detections (live or replayed), `full_frame` as planned for it.
  const TrackOutput& Update(StampNs stamp_ns, std::int64_t frame,
                            std::span<const TagDetection> detections, bool full_frame);
  // Where to detect in the next frame: the can's region predicted from the prop state's velocity
  // one frame interval ahead, its margin grown by the prediction's uncertainty (and the table
  // tags' regions while the camera pose is measured), or the full frame on loss, before the
  // camera pose is known, or every roi.full_frame_interval frames.
  DetectionPlan Plan() const;
  const TrackOutput& output() const { return out_; }
  const TrackingConfig& def() const { return def_; }

 private:
  void UpdateCamera(std::span<const TagDetection> detections, bool full_frame);
  // Static camera: the mean of static_refine_frames measurements is held.
  bool CameraHeld() const {
    return def_.pose.camera_mode == CameraMode::kStatic &&
           static_count_ >= def_.pose.static_refine_frames;
  }
  void AddRegion(DetectionPlan& plan, const Pose& T_camera_object,
                 std::span<const glm::dvec3> points, double margin_px) const;

  TrackingConfig def_;
  PropFilter filter_;
  TrackOutput out_;
  std::optional<Pose> T_camera_table_;  // current estimate (held in static mode)
  int static_count_ = 0;                // camera measurements averaged so far (static mode)
  glm::dvec3 static_p_sum_{0};
  glm::dvec4 static_q_sum_{0};
  std::optional<Pose> last_T_camera_can_;  // the last measurement, however old: a prior
  bool can_seen_last_frame_ = false;       // regions are predicted only from last frame's pose
  int frames_since_full_ = 0;
  StampNs frame_interval_ns_ = 33'333'333;  // between the last two frames (30 frames/s at first)
  std::vector<glm::dvec3> can_corners_;     // the cube's corners, can frame
};

// Detects in `image` as `plan` says (the regions or the full frame), and in the full frame when
// the regions hold none of the can's tags; returns whether the detections are a full-frame pass.
// `detect_ns`, if given, receives the time the detection took (steady_clock ns).
bool DetectPlanned(TagDetector& detector, const Tracker& tracker, const DetectionPlan& plan,
                   const GrayImage& image, std::vector<TagDetection>& detections,
                   std::int64_t* detect_ns = nullptr);

// One live frame: DetectPlanned as the tracker plans, then update. `detections` receives what
// was detected, for recording.
const TrackOutput& TrackFrame(TagDetector& detector, Tracker& tracker, const Frame& frame,
                              std::vector<TagDetection>& detections);

}  // namespace kobito::tracking
