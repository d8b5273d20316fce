// Where the frame loop's detections come from (frame_loop.hpp): a camera whose frames the tag
// detector reads where the tracker plans to, or a recorded tag track, whose detections the
// tracker takes as they were recorded. Either yields one FrameInput per frame.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {

// One frame's input; views valid until the source's next Next().
struct FrameInput {
  // Index, exposure stamp, size, pass and the tags found: what a tag track records.
  const tracking::TagTrackFrame* detections = nullptr;
  const tracking::GrayImage* image = nullptr;  // the camera's frame; null from a recorded track
  // The regions an ROI pass detected in, when known (a track does not store them: the tracker
  // that replays it plans them, the live run's when the tracking settings are the same).
  std::optional<std::span<const tracking::PixelRect>> regions;
  std::optional<tracking::SceneTruth> truth;  // the synthetic camera's ground truth
  std::int64_t detect_ns = 0;                 // the detector's time (steady_clock ns)
};

class DetectionSource {
 public:
  virtual ~DetectionSource() = default;
  // The next frame into `input`: its index, stamp and size, and its image if it has one.
  // kWaiting: no frame yet (within the camera's timeout); kEnd: no more. An error means the
  // source cannot go on.
  virtual Result<tracking::SourceStatus> Next(FrameInput& input) = 0;
  // The frame's detections into `input`, as `tracker` plans them.
  virtual void Detect(const tracking::Tracker& tracker, FrameInput& input) = 0;
  // The stamps are steady_clock exposure times (a camera): frame-in is the exposure. Else it is
  // the moment the loop takes the frame in.
  virtual bool stamps_are_exposures() const { return false; }
  // Names the source in the log: "/dev/video0", "synthetic camera", a track's file.
  virtual const std::string& name() const = 0;
};

class CameraDetections final : public DetectionSource {
 public:
  // `before_frame` is called before each attempt to take frame 0, 1, ...: the demo moves the
  // world its synthetic camera films there.
  CameraDetections(std::string name, tracking::FrameSource& source, tracking::TagDetector& detector,
                   std::function<void(std::int64_t frame)> before_frame = {});
  Result<tracking::SourceStatus> Next(FrameInput& input) override;
  void Detect(const tracking::Tracker& tracker, FrameInput& input) override;
  bool stamps_are_exposures() const override { return source_->stamps_are_exposures(); }
  const std::string& name() const override { return name_; }
  const tracking::Frame& last_frame() const { return frame_; }  // the last frame taken

 private:
  std::string name_;
  tracking::FrameSource* source_;
  tracking::TagDetector* detector_;
  std::function<void(std::int64_t)> before_frame_;
  std::int64_t taken_ = 0;
  tracking::Frame frame_;
  tracking::DetectionPlan plan_;
  tracking::TagTrackFrame detections_;
};

class TrackDetections final : public DetectionSource {
 public:
  // `regions`: plan each frame's ROI regions for FrameInput::regions (the detection log).
  TrackDetections(std::string name, const tracking::TagTrack& track, bool regions = false);
  Result<tracking::SourceStatus> Next(FrameInput& input) override;
  void Detect(const tracking::Tracker& tracker, FrameInput& input) override;
  const std::string& name() const override { return name_; }

 private:
  std::string name_;
  const tracking::TagTrack* track_;
  bool regions_;
  size_t next_ = 0;
  tracking::DetectionPlan plan_;
};

}  // namespace kobito::runtime
