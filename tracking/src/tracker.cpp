#include "kobito/tracking/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "kobito/tracking/projection.hpp"

namespace kobito::tracking {

Tracker::Tracker(const TrackingConfig& def) : def_(def), filter_(def.prop, def.can_size_m / 2) {
  const double h = def.can_size_m / 2;
  for (int i = 0; i < 8; ++i)
    can_corners_.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
}

void Tracker::UpdateCamera(std::span<const TagDetection> detections, bool full_frame) {
  const bool holding = CameraHeld();
  // A held camera pose is checked on full-frame passes: a window that was moved starts over.
  PosePriors priors{.previous = T_camera_table_, .T_camera_table = std::nullopt};
  out_.table = holding && !full_frame
                   ? std::nullopt
                   : SolveObjectPose(def_.camera, def_.table, detections, def_.pose, priors);
  if (!out_.table) return;
  if (holding) {
    const Pose& m = out_.table->T_camera_object;
    const Pose moved = Inverse(*T_camera_table_) * m;  // table-frame difference of the two poses
    if (glm::length(moved.p) <= def_.pose.static_moved_m &&
        AngleBetween(m.q, T_camera_table_->q) <= def_.pose.static_moved_rad)
      return;
    static_count_ = 0;
    static_p_sum_ = glm::dvec3(0);
    static_q_sum_ = glm::dvec4(0);
  }
  if (def_.pose.camera_mode == CameraMode::kMoving) {
    T_camera_table_ = out_.table->T_camera_object;
    return;
  }
  // Static window: the mean of the measurements so far (quaternions sign-aligned to the first).
  const Pose& m = out_.table->T_camera_object;
  glm::dvec4 q(m.q.w, m.q.x, m.q.y, m.q.z);
  if (static_count_ > 0 && glm::dot(q, static_q_sum_) < 0) q = -q;
  static_p_sum_ += m.p;
  static_q_sum_ += q;
  ++static_count_;
  const glm::dvec4 qn = glm::normalize(static_q_sum_);
  T_camera_table_ = Pose{static_p_sum_ / double(static_count_), glm::dquat(qn.x, qn.y, qn.z, qn.w)};
}

const TrackOutput& Tracker::Update(StampNs stamp_ns, std::int64_t frame,
                                   std::span<const TagDetection> detections, bool full_frame) {
  if (out_.stamp_ns != 0 && stamp_ns > out_.stamp_ns) frame_interval_ns_ = stamp_ns - out_.stamp_ns;
  out_.stamp_ns = stamp_ns;
  out_.frame = frame;
  out_.full_frame = full_frame;
  out_.detections = 0;
  for (const TagDetection& d : detections)
    out_.detections += def_.table.Find(d.id) || def_.can.Find(d.id) ? 1 : 0;
  frames_since_full_ = full_frame ? 0 : frames_since_full_ + 1;

  UpdateCamera(detections, full_frame);
  out_.camera_known = T_camera_table_.has_value();
  out_.camera_held = CameraHeld();
  if (out_.camera_known) out_.T_table_camera = Inverse(*T_camera_table_);

  // The prop state carried to this exposure is the steadier prior for the planar ambiguity; the
  // last raw pose when the prop state has none (camera unknown, or the can lost).
  std::optional<Pose> previous = last_T_camera_can_;
  if (T_camera_table_ && filter_.state().tracked)
    previous = *T_camera_table_ * filter_.Predict(stamp_ns).T_table_can;
  PosePriors priors{.previous = previous,
                    .T_camera_table = T_camera_table_,
                    .resting_height_m = def_.can_size_m / 2};
  out_.can = SolveObjectPose(def_.camera, def_.can, detections, def_.pose, priors);
  can_seen_last_frame_ = out_.can.has_value();
  if (out_.can) last_T_camera_can_ = out_.can->T_camera_object;
  out_.T_table_can_measured = std::nullopt;
  if (out_.can && out_.camera_known)
    out_.T_table_can_measured = out_.T_table_camera * out_.can->T_camera_object;
  out_.prop = filter_.Update(stamp_ns, out_.T_table_can_measured);
  return out_;
}

void Tracker::AddRegion(DetectionPlan& plan, const Pose& T_camera_object,
                        std::span<const glm::dvec3> points, double margin_px) const {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const glm::dvec3& p : points) {
    const glm::dvec3 pc = T_camera_object * p;
    if (pc.z <= 0.01) return;  // too close or behind: leave it to the full-frame pass
    const glm::dvec2 px = Project(def_.camera, pc);
    x0 = std::min(x0, px.x), y0 = std::min(y0, px.y), x1 = std::max(x1, px.x),
    y1 = std::max(y1, px.y);
  }
  const double m = margin_px;
  const double grow_x = std::max(0.0, def_.roi.min_size_px - (x1 - x0 + 2 * m)) / 2;
  const double grow_y = std::max(0.0, def_.roi.min_size_px - (y1 - y0 + 2 * m)) / 2;
  const int left = int(std::floor(x0 - m - grow_x)), top = int(std::floor(y0 - m - grow_y));
  const int right = int(std::ceil(x1 + m + grow_x)), bottom = int(std::ceil(y1 + m + grow_y));
  const int cl = std::clamp(left, 0, def_.camera.width_px),
            ct = std::clamp(top, 0, def_.camera.height_px);
  const int cr = std::clamp(right, 0, def_.camera.width_px),
            cb = std::clamp(bottom, 0, def_.camera.height_px);
  if (cr > cl && cb > ct) plan.regions.push_back({cl, ct, cr - cl, cb - ct});
}

DetectionPlan Tracker::Plan() const {
  DetectionPlan plan;
  const bool camera_held = def_.pose.camera_mode == CameraMode::kStatic &&
                           static_count_ >= def_.pose.static_refine_frames;
  if (!def_.roi.enabled || !can_seen_last_frame_ || !(camera_held || out_.table) ||
      frames_since_full_ + 1 >= def_.roi.full_frame_interval)
    return plan;
  plan.full_frame = false;
  // The can where the prop state expects it at the next exposure; the margin grows with how
  // unsure that is (a change of motion inflates it), projected at the can's distance.
  const PropPrediction next = filter_.Predict(out_.stamp_ns + frame_interval_ns_);
  const Pose T_camera_can = *T_camera_table_ * next.T_table_can;
  const double reach_m =
      next.sigma_m + next.sigma_rad * glm::length(can_corners_.front());  // a corner's motion
  const double f_px = std::max(def_.camera.fx_px, def_.camera.fy_px);
  const double margin_px = def_.roi.margin_px + def_.roi.margin_sigmas * f_px * reach_m /
                                                    std::max(T_camera_can.p.z, 0.01);
  AddRegion(plan, filter_.state().tracked ? T_camera_can : *last_T_camera_can_, can_corners_,
            margin_px);
  // The table's tags while the camera pose is measured every frame.
  if (!camera_held) {
    for (const TagPlacement& tag : def_.table.tags) {
      std::vector<glm::dvec3> corners;
      for (const glm::dvec3& c : TagCornersInTag(tag.size_m))
        corners.push_back(tag.T_object_tag * c);
      AddRegion(plan, *T_camera_table_, corners, def_.roi.margin_px);
    }
  }
  return plan;
}

bool DetectPlanned(TagDetector& detector, const Tracker& tracker, const DetectionPlan& plan,
                   const GrayImage& image, std::vector<TagDetection>& detections,
                   std::int64_t* detect_ns) {
  const auto start = std::chrono::steady_clock::now();
  detections =
      plan.full_frame ? detector.Detect(image) : detector.DetectInRegions(image, plan.regions);
  // The can not found where it was expected: look in the whole frame rather than lose it.
  bool full_frame = plan.full_frame;
  if (!full_frame && std::ranges::none_of(detections, [&](const TagDetection& d) {
        return tracker.def().can.Find(d.id) != nullptr;
      })) {
    detections = detector.Detect(image);
    full_frame = true;
  }
  if (detect_ns)
    *detect_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::steady_clock::now() - start)
                     .count();
  return full_frame;
}

const TrackOutput& TrackFrame(TagDetector& detector, Tracker& tracker, const Frame& frame,
                              std::vector<TagDetection>& detections) {
  const bool full_frame = DetectPlanned(detector, tracker, tracker.Plan(), frame.image, detections);
  return tracker.Update(frame.stamp_ns, frame.index, detections, full_frame);
}

}  // namespace kobito::tracking
