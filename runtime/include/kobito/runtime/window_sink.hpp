// The frame loop's first sink (frame_loop.hpp): the Kobito Window draws a frame's Kobitos and
// tracked can over the very camera frame their poses came from, or, for a recorded track, which
// holds no images, over the synthetic scene rendered from the tracked camera and can; shows it
// when the window is shown, keeps every N-th frame as PNG when asked.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/window/scene.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

struct FrameResult;

struct WindowSinkOptions {
  bool shown = false;  // its events are polled; closing it ends the loop
  double can_size_m = 0.0;
  // The background of frames without an image (a recorded track); needed for those. Frames
  // before the camera's pose is known are then not drawn.
  const tracking::SceneRenderer* background = nullptr;
  int png_every = 0;                   // > 0: every N-th frame as PNG ...
  std::filesystem::path png_dir = {};  // ... into this folder, NNNNNN.png (the frame's index)
};

// What DrawTracked fills per frame for the window and its debug overlay; sized on first use, so
// steady-state frames do not allocate.
struct DrawScratch {
  std::vector<window::KobitoDraw> draws;
  std::vector<window::TagOutline> tags;
  std::vector<window::KobitoLabel> labels;
  std::vector<window::StageTime> timing;
};

class WindowSink {
 public:
  WindowSink(window::KobitoWindow& window, WindowSinkOptions options);

  // Draws frame `n` (0, 1, ... of the loop) of `result` as the options say, adding the draw's
  // time (not the background's) to `timing`'s kDraw and the frame-out latency to kFrameOut.
  // Fails when a PNG cannot be written.
  Result<void> Take(const FrameResult& result, std::int64_t n, FrameTiming& timing);
  // Polls a shown window's events: true once it has been closed.
  bool Closed();

  bool shown() const { return options_.shown; }
  std::int64_t pngs() const { return pngs_; }

 private:
  window::KobitoWindow* window_;
  WindowSinkOptions options_;
  DrawScratch scratch_;
  tracking::GrayImage background_;
  std::int64_t pngs_ = 0;
};

// Draws `image` with the pipeline's Kobitos and the tracked can over it; before the camera's
// pose is known, the image alone. The overlay gets this frame's `detections`, each Kobito's
// posture, action and keyframe-space point, and `timing` (the stages measured so far).
window::DrawStats DrawTracked(window::KobitoWindow& window, const tracking::GrayImage& image,
                              const tracking::TrackOutput& out, const Pipeline& pipeline,
                              double can_size_m, std::span<const tracking::TagDetection> detections,
                              const FrameTiming& timing, DrawScratch& scratch);

}  // namespace kobito::runtime
