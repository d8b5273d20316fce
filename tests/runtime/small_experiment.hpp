// A copy of the default data whose force experiment is small: one point (waist, centre line),
// three directions (0, 90, 180 degrees), both strengths: 6 runs, for tests of the command's
// outputs rather than of its counts.
#pragma once

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "kobito/config/data_dir.hpp"
#include "temp_dir.hpp"

namespace kobito::test_support {

inline std::filesystem::path SmallExperimentData() {
  const auto data = FreshDir("data");
  std::filesystem::copy(
      DefaultDataDir(), data,
      std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(data / "experiment.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string small =
      std::regex_replace(text.str(), std::regex("heights = \\[0\\.2[^\\]]*\\]"), "heights = [0.5]");
  small = std::regex_replace(small, std::regex("lateral = \\[-0\\.8[^\\]]*\\]"), "lateral = [0.0]");
  small = std::regex_replace(small, std::regex("directions_deg = \\[[^\\]]*\\]"),
                             "directions_deg = [0.0, 90.0, 180.0]");
  // [observer] indexes the grid: only index 0 of the shortened lists is left.
  small = std::regex_replace(small, std::regex("(heights|lateral) = \\[0, [0-9], [0-9]\\]"),
                             "$1 = [0]");
  small =
      std::regex_replace(small, std::regex("directions = \\[0, 2, 4\\]"), "directions = [0, 1, 2]");
  std::ofstream(data / "experiment.toml") << small;
  return data;
}

}  // namespace kobito::test_support
