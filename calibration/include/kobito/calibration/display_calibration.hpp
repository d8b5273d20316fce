// Display calibration's file work (docs/calibration.md, "Display"): the homography fitted to the
// point pairs a technician collects (their file: kobito/config/display_calibration_def.hpp), and
// the [display] table of the site file. The blink test that measures latency needs a window:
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
#include "kobito/config/display_calibration_def.hpp"
#include "kobito/config/error.hpp"

namespace kobito::calibration {

struct ScreenHomography {
  glm::dmat3 screen_from_image{1.0};  // camera px -> screen px, [2][2] = 1
  std::vector<double> residual_px;    // per pair: |H camera - screen| on the screen
  double rms_px = 0;
};

// The least-squares homography (OpenCV findHomography) through at least 4 pairs, no 3 of the
// first 4 on one line. `where` names the pairs' origin in errors.
Result<ScreenHomography> FitScreenHomography(std::span<const PointPair> pairs,
                                             std::string_view where);

// Writes `display` as the site file's [display] table (SaveSiteSection), `comment` on top.
Result<void> SaveDisplaySection(const std::filesystem::path& file,
                                const DisplayCalibration& display, std::string_view comment);

}  // namespace kobito::calibration
