#include "kobito/runtime/detection_source.hpp"

namespace kobito::runtime {

namespace tr = kobito::tracking;

namespace {

std::optional<std::span<const tr::PixelRect>> RegionsOf(const tr::DetectionPlan& plan) {
  if (plan.full_frame) return std::nullopt;
  return plan.regions;
}

}  // namespace

CameraDetections::CameraDetections(std::string name, tr::FrameSource& source,
                                   tr::TagDetector& detector,
                                   std::function<void(std::int64_t frame)> before_frame)
    : name_(std::move(name)),
      source_(&source),
      detector_(&detector),
      before_frame_(std::move(before_frame)) {}

Result<tr::SourceStatus> CameraDetections::Next(FrameInput& input) {
  if (before_frame_) before_frame_(taken_);
  auto status = source_->Next(frame_);
  if (!status || *status != tr::SourceStatus::kFrame) return status;
  ++taken_;
  detections_.frame = frame_.index;
  detections_.stamp_ns = frame_.stamp_ns;
  detections_.width_px = frame_.image.width;
  detections_.height_px = frame_.image.height;
  detections_.detections.clear();
  input = {.detections = &detections_,
           .image = &frame_.image,
           .regions = std::nullopt,
           .truth = source_->truth()};
  return status;
}

void CameraDetections::Detect(const tr::Tracker& tracker, FrameInput& input) {
  plan_ = tracker.Plan();
  detections_.full_frame = tr::DetectPlanned(*detector_, tracker, plan_, frame_.image,
                                             detections_.detections, &input.detect_ns);
  input.regions = RegionsOf(plan_);
}

TrackDetections::TrackDetections(std::string name, const tr::TagTrack& track, bool regions)
    : name_(std::move(name)), track_(&track), regions_(regions) {}

Result<tr::SourceStatus> TrackDetections::Next(FrameInput& input) {
  if (next_ >= track_->frames.size()) return tr::SourceStatus::kEnd;
  input = FrameInput{};
  input.detections = &track_->frames[next_++];
  return tr::SourceStatus::kFrame;
}

void TrackDetections::Detect(const tr::Tracker& tracker, FrameInput& input) {
  if (!regions_) return;
  plan_ = tracker.Plan();
  input.regions = RegionsOf(plan_);
}

}  // namespace kobito::runtime
