// `kobito calibrate display` as a technician runs it (needs a display: it lists the monitors):
// the chosen rotation, mirroring and mapping and a homography fitted to point pairs end up in the
// site file's [display] table with the rest of the file kept; a bad point pairs file is named by
// file:line and a camera that never sees the blink patch is told where to look, and neither
// touches the site file.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "../run_kobito.hpp"
#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/image.hpp"

namespace kobito::runtime {
namespace {

namespace fs = std::filesystem;
using test_support::RunKobito;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

class CalibrateDisplayCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("kobito_display_{}_{}", ::getpid(),
                       testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // The default site file, its relative paths made absolute so that it works from here.
    std::string text = ReadText(DefaultDataDir() / "site_calibration.toml");
    const std::string data = DefaultDataDir().string() + "/";
    for (size_t at = 0; (at = text.find("= \"tracking/", at)) != std::string::npos;)
      text.insert(at + 3, data), at += data.size();
    site_ = dir_ / "site.toml";
    std::ofstream(site_) << text;
    ASSERT_TRUE(calibration::LoadSiteCalibration(site_, {}));
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Run(const std::string& args, int want_exit) {
    const auto out = RunKobito("calibrate display --site " + site_.string() + " " + args,
                               "ASAN_OPTIONS=detect_leaks=0");
    EXPECT_EQ(out.exit_code, want_exit) << out.text;
    return out.text;
  }
  fs::path dir_, site_;
};

TEST_F(CalibrateDisplayCli, SavesRotationMirrorAndMappingKeepingTheRest) {
  const std::string before = ReadText(site_);
  const std::string out = Run("--rotation 90 --mirror horizontal --mapping crop", 0);
  EXPECT_NE(out.find("saved [display]"), std::string::npos) << out;
  auto site = calibration::LoadSiteCalibration(site_, {});
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->display.mapping.rotation_deg, 90);
  EXPECT_EQ(site->display.mapping.mirror, DisplayMapping::Mirror::kHorizontal);
  EXPECT_EQ(site->display.mapping.fill, DisplayMapping::Fill::kCrop);
  EXPECT_EQ(site->site, "default (synthetic scene)");
  // Everything before [display] is as it was.
  const std::string after = ReadText(site_);
  EXPECT_EQ(after.substr(0, before.find("[display]")), before.substr(0, before.find("[display]")));
  EXPECT_FALSE(fs::exists(site_.string() + ".partial"));
}

// The defect of issue 14: a site name written as a multi-line string with a line "[display]"
// lost lines and left invalid TOML. The file is rewritten by parsing it: the string, the comments
// and the CRLF line ends stay as they were.
TEST_F(CalibrateDisplayCli, AMultiLineStringThatLooksLikeATableIsKept) {
  std::string text = ReadText(site_);
  const std::string name = "Museum für Kobito\n[display]\nmonitor = 7\n";
  const std::string plain = "site = \"default (synthetic scene)\"";
  text.replace(text.find(plain), plain.size(),
               "site = \"\"\"\nMuseum für Kobito\n[display]\nmonitor = 7\n\"\"\"  # Größe");
  for (size_t at = 0; (at = text.find('\n', at)) != std::string::npos; at += 2)
    text.insert(at, "\r");
  std::ofstream(site_, std::ios::binary) << text;
  ASSERT_EQ(calibration::LoadSiteCalibration(site_, {})->site, name);

  Run("--rotation 180", 0);
  auto site = calibration::LoadSiteCalibration(site_, {});
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->site, name);
  EXPECT_EQ(site->display.mapping.rotation_deg, 180);
  const std::string after = ReadText(site_);
  const size_t display = text.find("\r\n[display]\r\n", text.find("\"\"\"  # Größe"));
  ASSERT_NE(display, std::string::npos);
  EXPECT_EQ(after.substr(0, display), text.substr(0, display));  // all before the table
  size_t bare_lf = 0;
  for (size_t i = 0; i < after.size(); ++i)
    bare_lf += after[i] == '\n' && (i == 0 || after[i - 1] != '\r');
  EXPECT_EQ(bare_lf, 0u) << after;
}

TEST_F(CalibrateDisplayCli, FitsAHomographyToPointPairs) {
  // Screen = H * camera for H = [[0.5, 0.02, 100], [-0.01, 0.6, 50], [1e-5, 2e-5, 1]].
  std::ofstream points(dir_ / "points.txt");
  points << "# camera_x camera_y screen_x screen_y\n";
  for (auto [x, y] : {std::pair{100.0, 80.0}, {1180, 90}, {1170, 650}, {120, 640}, {640, 360}}) {
    const double w = 1e-5 * x + 2e-5 * y + 1;
    points << fmt::format("{} {}, {:.6f} {:.6f}\n", x, y, (0.5 * x + 0.02 * y + 100) / w,
                          (-0.01 * x + 0.6 * y + 50) / w);
  }
  points.close();
  const std::string out = Run("--points " + (dir_ / "points.txt").string(), 0);
  EXPECT_NE(out.find("homography through 5 point pairs"), std::string::npos) << out;
  auto site = calibration::LoadSiteCalibration(site_, {});
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->display.mapping.fill, DisplayMapping::Fill::kHomography);
  const std::array<double, 9> want = {0.5, 0.02, 100, -0.01, 0.6, 50, 1e-5, 2e-5, 1};
  for (size_t i = 0; i < 9; ++i)
    EXPECT_NEAR(site->display.mapping.screen_from_image[int(i % 3)][int(i / 3)], want[i],
                1e-6 * std::max(1.0, want[i]))
        << i;  // the file's row-major order
}

TEST_F(CalibrateDisplayCli, ABadPointsFileIsNamedByLineAndNothingIsWritten) {
  const std::string before = ReadText(site_);
  std::ofstream(dir_ / "points.txt") << "10 20 30 40\n# fine\n10 20 3O 40\n";
  const std::string out = Run("--points " + (dir_ / "points.txt").string(), 2);
  EXPECT_NE(out.find((dir_ / "points.txt").string() + ":3: '3O' is not a number"),
            std::string::npos)
      << out;
  std::ofstream(dir_ / "short.txt") << "10 20 30 40\n1 2 3\n";
  const std::string out2 = Run("--points " + (dir_ / "short.txt").string(), 2);
  EXPECT_NE(out2.find("short.txt:2: expected 4 numbers"), std::string::npos) << out2;
  EXPECT_EQ(ReadText(site_), before);
}

TEST_F(CalibrateDisplayCli, ACameraThatNeverSeesTheBlinkSavesNothing) {
  const std::string before = ReadText(site_);
  // A "camera" filming a grey wall: a folder of identical frames of the camera's size.
  auto site = calibration::LoadSiteCalibration(site_, {});
  ASSERT_TRUE(site);
  const fs::path wall = dir_ / "wall";
  fs::create_directories(wall);
  const std::vector<std::uint8_t> grey(size_t(site->camera.width_px) * site->camera.height_px, 100);
  for (int i = 0; i < 64; ++i)
    ASSERT_TRUE(tracking::SavePng(wall / fmt::format("{:03}.png", i), site->camera.width_px,
                                  site->camera.height_px, 1, grey));
  const std::string out = Run("--latency --camera " + wall.string(), 1);
  EXPECT_NE(out.find("the camera never saw the blink patch at monitor 0"), std::string::npos)
      << out;
  EXPECT_NE(out.find("point the camera at the screen"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing saved"), std::string::npos) << out;
  EXPECT_EQ(ReadText(site_), before);
}

}  // namespace
}  // namespace kobito::runtime
