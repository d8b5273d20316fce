// The files display calibration reads: display_calibration.toml (the default loads, a user's file
// inherits what it leaves out, bad values name file, line and field) and point-pair files (errors
// name file:line).
#include "kobito/config/display_calibration_def.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(DisplayCalibrationDef, DefaultLoads) {
  auto def = LoadBlinkTestDef(DefaultDisplayCalibrationFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->blinks, 20);
  EXPECT_EQ(def->cell_px, 16);
  EXPECT_EQ(def->min_contrast, 40.0);
}

TEST(DisplayCalibrationDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultDisplayCalibrationFile(),
                                                    LoadBlinkTestDef);
}

TEST(DisplayCalibrationDef, TooFewBlinksNameFileLineAndField) {
  auto def = LoadBlinkTestDef(test_support::EditedDefault("calibration/display_calibration.toml",
                                                          R"(blinks = \d+)", "blinks = 2"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(def.error().message(),
                                std::regex(R"(display_calibration\.toml:\d+: blink\.blinks: )")))
      << def.error().message();
}

std::filesystem::path WritePairs(const std::string& text) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto path = std::filesystem::temp_directory_path() / ("kobito_pairs_" + test + ".txt");
  std::ofstream(path, std::ios::trunc) << text;
  return path;
}

TEST(PointPairs, CommentsCommasAndBlankLinesAreRead) {
  const auto file = WritePairs(
      "# camera_x camera_y screen_x screen_y\n10 20 30 40\n\n11,21, 31 41 # right\n12 22 32 "
      "42\n13 23 33 43\n");
  auto pairs = LoadPointPairs(file);
  ASSERT_TRUE(pairs) << pairs.error().message();
  ASSERT_EQ(pairs->size(), 4u);
  EXPECT_EQ((*pairs)[1].camera_px, glm::dvec2(11, 21));
  EXPECT_EQ((*pairs)[1].screen_px, glm::dvec2(31, 41));
  EXPECT_EQ((*pairs)[1].line, 4);
  std::filesystem::remove(file);
}

TEST(PointPairs, ABadLineAndTooFewPairsNameTheFile) {
  const auto bad = WritePairs("10 20 30 40\n10 20 x 40\n");
  auto word = LoadPointPairs(bad);
  ASSERT_FALSE(word);
  EXPECT_EQ(word.error().message(), bad.string() + ":2: 'x' is not a number");
  const auto three = WritePairs("10 20 30 40\n10 20 30\n");
  auto short_line = LoadPointPairs(three);
  ASSERT_FALSE(short_line);
  EXPECT_EQ(short_line.error().message(),
            three.string() + ":2: expected 4 numbers (camera_x camera_y screen_x screen_y), got 3");
  const auto few = WritePairs("10 20 30 40\n");
  auto one = LoadPointPairs(few);
  ASSERT_FALSE(one);
  EXPECT_EQ(
      one.error().message(),
      few.string() + ": 1 point pair(s): a homography needs at least 4, spread over the screen");
  std::filesystem::remove(bad);
  std::filesystem::remove(few);
}

}  // namespace
}  // namespace kobito
