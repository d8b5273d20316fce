// Frame sources behind one interface: the synthetic scene, video files and image sequences
// (v4l2_source.hpp adds cameras). Every frame carries its exposure stamp.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_def.hpp"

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
};

// What the synthetic camera films at frame i (the camera's and the can's poses).
using SceneScript = std::function<SceneTruth(std::int64_t frame)>;

// The synthetic scene; frame i is stamped i / fps seconds after `start_ns`. The poses come from
// `script`, by default the scene's scripted motion (ScriptedTruth).
Result<std::unique_ptr<FrameSource>> OpenSyntheticSource(const TrackingDef& def,
                                                         const SyntheticSceneDef& scene,
                                                         glm::dvec2 table_size_m, StampNs start_ns,
                                                         SceneScript script = {});

// A video file (OpenCV VideoCapture; stamps from the file's timestamps) or, for a directory, its
// image files in name order at `fps`. Frames are converted to grey; their size must be the
// camera model's.
Result<std::unique_ptr<FrameSource>> OpenFileSource(const std::filesystem::path& path,
                                                    const CameraModel& camera, double fps);

}  // namespace kobito::tracking
