// The blink test of the display calibration (docs/calibration.md, "Display"): drives the Kobito
// Window and the camera to measure how long the camera takes to see what the window shows.
#pragma once

#include <functional>
#include <glm/vec2.hpp>
#include <string_view>
#include <vector>

#include "kobito/config/display_calibration_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

// The blink test: the window shows an all-black image, then an all-white one, so that the camera
// frames say which parts of the camera image see the screen; then it flips between them, and
// each flip's latency is the exposure stamp of the first camera frame that sees it minus the
// time the flip was shown (Draw returned, the buffers swapped). Its settings:
// BlinkTestDef (config/default/calibration/display_calibration.toml).

struct BlinkResult {
  std::vector<double> latency_ms;  // per flip
  double frame_ms = 0;             // the camera's median frame interval
  double median_ms = 0, p90_ms = 0;
  double median_frames = 0, p90_frames = 0;  // in camera frame intervals
  int screen_cells = 0, cells = 0;           // cells that saw the screen, of all
};

// `image_px`: the window's camera model size (the size of the frames it draws); `now`: the clock
// of the camera's stamps (steady_clock ns for V4L2); `patch`: where the patch is, for messages.
// Fails naming the camera when it never sees the patch, the source ends, or the window is closed.
Result<BlinkResult> MeasureBlinkLatency(window::KobitoWindow& window, glm::ivec2 image_px,
                                        tracking::FrameSource& camera,
                                        const std::function<StampNs()>& now,
                                        const BlinkTestDef& def, std::string_view patch);

}  // namespace kobito::runtime
