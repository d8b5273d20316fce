// `kobito experiment forces` draws a contact sheet per motion pattern with the Kobito Window's
// renderer (needs a display: scripts/test provides Xvfb). On a small grid: every pattern's sheet
// exists, has the size [sheet] gives, shows the Kobito, the force's red arrow on its first frame,
// and motion from frame to frame.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "../run_kobito.hpp"
#include "kobito/config/data_dir.hpp"
#include "small_experiment.hpp"
#include "temp_dir.hpp"

namespace {

using kobito::test_support::FreshDir;
using kobito::test_support::RunKobito;

TEST(ExperimentSheets, EveryPatternHasASheetShowingTheKobitoTheForceAndTheMotion) {
  const auto data = kobito::test_support::SmallExperimentData(), out = FreshDir("out");
  // Mesa's GL driver leaves 112 bytes at exit that LeakSanitizer reports (as for the demo's tests).
  auto r = RunKobito("experiment forces --data " + data.string() + " --out " + out.string(),
                     "ASAN_OPTIONS=detect_leaks=0");
  ASSERT_EQ(r.exit_code, 0) << r.text;
  std::ifstream md(out / "patterns.md");
  std::stringstream patterns;
  patterns << md.rdbuf();
  const std::regex sheet_ref("\\((pattern_[0-9]+\\.png)\\)");
  int sheets = 0;
  const std::string listed = patterns.str();
  for (auto it = std::sregex_iterator(listed.begin(), listed.end(), sheet_ref);
       it != std::sregex_iterator(); ++it) {
    ++sheets;
    const std::string name = (*it)[1];
    const cv::Mat sheet = cv::imread((out / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(sheet.empty()) << name;
    // [sheet]: 240 x 180 thumbnails, 8 columns, under a 22 px title.
    ASSERT_EQ((sheet.rows - 22) % 180, 0) << name;
    ASSERT_EQ(sheet.cols % 240, 0) << name;
    const cv::Mat first = sheet(cv::Rect(0, 22, 240, 180));
    int red = 0, green = 0;
    for (int y = 0; y < first.rows; ++y)
      for (int x = 0; x < first.cols; ++x) {
        const cv::Vec3b p = first.at<cv::Vec3b>(y, x);
        red += p[2] > 180 && p[1] < 60 && p[0] < 60;
        green += p[1] > 100 && p[1] > p[2] + 40 && p[1] > p[0] + 40;
      }
    EXPECT_GT(red, 20) << name << ": no force arrow on the first frame";
    EXPECT_GT(green, 200) << name << ": no Kobito on the first frame";
    if (sheet.cols >= 2 * 240) {
      const cv::Mat later = sheet(cv::Rect(sheet.cols - 240, 22, 240, 180));
      EXPECT_GT(cv::norm(first, later, cv::NORM_L1), 1e4) << name << ": nothing moved";
    }
  }
  EXPECT_GE(sheets, 2) << listed;
}

}  // namespace
