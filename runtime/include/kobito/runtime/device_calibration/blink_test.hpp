// The blink test of the display calibration (docs/calibration.md, "Display"): drives the Kobito
// Window and the camera to measure how long the camera takes to see what the window shows.
#pragma once

#include <functional>
#include <glm/vec2.hpp>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

// The blink test: the window shows an all-black image, then an all-white one, so that the camera
// frames say which parts of the camera image see the screen; then it flips between them, and
// each flip's latency is the exposure stamp of the first camera frame that sees it minus the
// time the flip was shown (Draw returned, the buffers swapped).
struct BlinkOptions {
  int blinks = 20;
  int settle_frames = 30;    // camera frames each of black and white is held at the start
  int max_wait_frames = 90;  // a flip not seen within this many frames: the screen is not seen
  int hold_frames = 3;       // frames a flip stays on after it was seen
  double min_contrast = 40;  // grey levels between black and white for a cell to see the screen
  int min_cells = 4;         // cells (16x16 camera px) that must see the screen
  std::string patch = "the whole screen";  // where the patch is, for messages
};

struct BlinkResult {
  std::vector<double> latency_ms;  // per flip
  double frame_ms = 0;             // the camera's median frame interval
  double median_ms = 0, p90_ms = 0;
  double median_frames = 0, p90_frames = 0;  // in camera frame intervals
  int screen_cells = 0, cells = 0;           // cells that saw the screen, of all
};

// `image_px`: the window's camera model size (the size of the frames it draws); `now`: the clock
// of the camera's stamps (steady_clock ns for V4L2). Fails naming the camera when it never sees
// the patch, the source ends, or the window is closed.
Result<BlinkResult> MeasureBlinkLatency(KobitoWindow& window, glm::ivec2 image_px,
                                        tracking::FrameSource& camera,
                                        const std::function<StampNs()>& now,
                                        const BlinkOptions& options);

}  // namespace kobito::runtime
