#include "kobito/config/display_calibration_def.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {

std::filesystem::path DefaultDisplayCalibrationFile() {
  return DefaultDataDir() / "calibration" / "display_calibration.toml";
}

Result<BlinkTestDef> LoadBlinkTestDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultDisplayCalibrationFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader blink = doc->root().Table("blink");
  BlinkTestDef d;
  d.blinks = blink.Integer("blinks", Between(3, 1000));
  d.settle_frames = blink.Integer("settle_frames", Between(3, 10000));
  d.max_wait_frames = blink.Integer("max_wait_frames", Between(1, 10000));
  d.hold_frames = blink.Integer("hold_frames", Between(0, 10000));
  d.cell_px = blink.Integer("cell_px", Between(1, 1024));
  d.min_contrast = blink.Number("min_contrast", {.min = 0.0, .max = 255.0, .min_open = true});
  d.min_cells = blink.Integer("min_cells", Between(1, 1000000));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

Result<std::vector<PointPair>> LoadPointPairs(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return Fail(file.string(), "cannot read the point pairs file");
  std::vector<PointPair> pairs;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::ranges::replace(line, ',', ' ');
    std::istringstream fields(line);
    std::vector<double> v;
    std::string word;
    while (fields >> word) {
      double x = 0;
      const char* end = word.data() + word.size();
      const auto [at, ec] = std::from_chars(word.data(), end, x);
      if (ec != std::errc() || at != end || !std::isfinite(x))
        return Fail(fmt::format("{}:{}", file.string(), number),
                    fmt::format("'{}' is not a number", word));
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() != 4)
      return Fail(fmt::format("{}:{}", file.string(), number),
                  fmt::format("expected 4 numbers (camera_x camera_y screen_x screen_y), got {}",
                              v.size()));
    pairs.push_back({{v[0], v[1]}, {v[2], v[3]}, number});
  }
  if (pairs.size() < 4)
    return Fail(file.string(),
                fmt::format("{} point pair(s): a homography needs at least 4, spread over the "
                            "screen",
                            pairs.size()));
  return pairs;
}

}  // namespace kobito
