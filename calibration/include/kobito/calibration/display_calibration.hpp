// Display calibration's file work (docs/calibration.md, "Display"): the point pairs a technician
// collects for a homography mapping, the homography fitted to them, and the [display] table of
// the site file. The blink test that measures latency needs a window:
// runtime/device_calibration/blink_test.
#pragma once

#include <array>
#include <filesystem>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <span>
#include <string_view>
#include <vector>

#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/error.hpp"

namespace kobito::calibration {

// A point seen at `camera_px` in the camera image that must be shown at `screen_px` on the
// screen (both OpenCV pixels: (0, 0) is the top-left pixel's centre).
struct PointPair {
  glm::dvec2 camera_px{0.0};
  glm::dvec2 screen_px{0.0};
  int line = 0;  // in the file it was read from
};

// A text file, one pair a line: `camera_x camera_y screen_x screen_y` (spaces or commas), `#`
// starts a comment. Errors name file:line.
Result<std::vector<PointPair>> LoadPointPairs(const std::filesystem::path& file);

struct ScreenHomography {
  glm::dmat3 screen_from_image{1.0};  // camera px -> screen px, [2][2] = 1
  std::vector<double> residual_px;    // per pair: |H camera - screen| on the screen
  double rms_px = 0;
};

// The least-squares homography (OpenCV findHomography) through at least 4 pairs, no 3 of the
// first 4 on one line. `where` names the pairs' origin in errors.
Result<ScreenHomography> FitScreenHomography(std::span<const PointPair> pairs,
                                             std::string_view where);

// config/default/calibration/display_calibration.toml: the blink test's settings
// (runtime::MeasureBlinkLatency).
struct BlinkTestDef {
  int blinks = 0;           // flips measured
  int settle_frames = 0;    // camera frames each of black and white is held at the start
  int max_wait_frames = 0;  // a flip not seen within this many frames: the screen is not seen
  int hold_frames = 0;      // frames a flip stays on after it was seen
  int cell_px = 0;          // edge of the camera image's cells, camera pixels
  double min_contrast = 0;  // grey levels between black and white for a cell to see the screen
  int min_cells = 0;        // cells that must see the screen
};

// Reads the file's [blink] table; errors name file:line: field.
Result<BlinkTestDef> LoadBlinkTestDef(const std::filesystem::path& file);

// Writes `display` as the site file's [display] table (SaveSiteSection), `comment` on top.
Result<void> SaveDisplaySection(const std::filesystem::path& file,
                                const DisplayCalibration& display, std::string_view comment);

}  // namespace kobito::calibration
