// The files display calibration reads (docs/calibration.md, "Display"): its settings,
// config/default/calibration/display_calibration.toml (the blink test's, read over the embedded
// default), and the point pairs a technician collects for a homography mapping. The calibration
// module fits the homography (kobito/calibration/display_calibration.hpp); the blink test runs in
// kobito/runtime/device_calibration/blink_test.hpp.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito {

// [blink]: the blink test's settings (runtime::MeasureBlinkLatency).
struct BlinkTestDef {
  int blinks = 0;           // flips measured
  int settle_frames = 0;    // camera frames each of black and white is held at the start
  int max_wait_frames = 0;  // a flip not seen within this many frames: the screen is not seen
  int hold_frames = 0;      // frames a flip stays on after it was seen
  int cell_px = 0;          // edge of the camera image's cells, camera pixels
  double min_contrast = 0;  // grey levels between black and white for a cell to see the screen
  int min_cells = 0;        // cells that must see the screen

  bool operator==(const BlinkTestDef&) const = default;
};

// The embedded default: calibration/display_calibration.toml of DefaultDataDir().
std::filesystem::path DefaultDisplayCalibrationFile();

// Reads the [blink] table of `file` over DefaultDisplayCalibrationFile() (a field the file leaves
// out is the default file's); errors name file:line: field.
Result<BlinkTestDef> LoadBlinkTestDef(const std::filesystem::path& file);

// A point seen at `camera_px` in the camera image that must be shown at `screen_px` on the
// screen (both OpenCV pixels: (0, 0) is the top-left pixel's centre).
struct PointPair {
  glm::dvec2 camera_px{0.0};
  glm::dvec2 screen_px{0.0};
  int line = 0;  // in the file it was read from
};

// A text file, one pair a line: `camera_x camera_y screen_x screen_y` (spaces or commas), `#`
// starts a comment; at least 4 pairs. Errors name file:line.
Result<std::vector<PointPair>> LoadPointPairs(const std::filesystem::path& file);

}  // namespace kobito
