// Frame sources behind one interface: the synthetic scene, video files and image sequences
// (v4l2_source.hpp adds cameras). Every frame carries its exposure stamp.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

enum class SourceStatus {
  kFrame,    // `out` holds the next frame
  kWaiting,  // no frame this time (timeout, or a lost camera being reopened); call again
  kEnd,      // a finite source is exhausted
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame into `out` (its buffer is reused). Returns within the source's timeout.
  // An error means the source cannot go on (an unreadable file).
  virtual Result<SourceStatus> Next(Frame& out) = 0;
  // Ground truth of the last frame, for the synthetic source only.
  virtual std::optional<SceneTruth> truth() const { return std::nullopt; }
  // The frames' stamps are steady_clock exposure times (a camera): the moment a frame came in is
  // its stamp. Else (a file, the synthetic scene) it is the moment the frame is taken.
  virtual bool stamps_are_exposures() const { return false; }
};

// The synthetic scene: frame i shows ScriptedTruth(scene.motion, i), or the can where
// SetCanPose put it, rendered with noise seed i * 7919 + scene.seed, and is stamped i / fps
// seconds after `start_ns`.
class SyntheticSource final : public FrameSource {
 public:
  SyntheticSource(SceneRenderer renderer, const SyntheticSceneDef& scene, double can_size_m,
                  StampNs start_ns);
  Result<SourceStatus> Next(Frame& out) override;
  std::optional<SceneTruth> truth() const override { return truth_; }
  // From the next frame on, the can stands at T_table_can (table frame, centre of the cube)
  // instead of following the script: `kobito demo` moves it. The camera keeps its scripted motion.
  void SetCanPose(const Pose& T_table_can) { can_override_ = T_table_can; }
  // The stamp the next frame will have.
  StampNs next_stamp_ns() const;
  // The source ends (kEnd) after `frames` frames in all.
  void EndAfter(std::int64_t frames) { end_ = frames; }

 private:
  SceneRenderer renderer_;
  SyntheticSceneDef scene_;
  double can_size_m_;
  StampNs start_ns_;
  std::int64_t index_ = 0;
  std::optional<Pose> can_override_;
  std::optional<SceneTruth> truth_;
  std::optional<std::int64_t> end_;
};

Result<std::unique_ptr<SyntheticSource>> OpenSyntheticSource(const TrackingConfig& def,
                                                             const SyntheticSceneDef& scene,
                                                             glm::dvec2 table_size_m,
                                                             StampNs start_ns);

// A video file (OpenCV VideoCapture; stamps from the file's timestamps) or, for a directory, its
// image files in name order at `fps`. Frames are converted to grey; their size must be the
// camera model's.
// The image files (png, jpg, pgm, bmp, tif) in `dir`, in name order; none is an error.
Result<std::vector<std::filesystem::path>> ListImageFiles(const std::filesystem::path& dir);

Result<std::unique_ptr<FrameSource>> OpenFileSource(const std::filesystem::path& path,
                                                    const CameraModel& camera, double fps);

}  // namespace kobito::tracking
