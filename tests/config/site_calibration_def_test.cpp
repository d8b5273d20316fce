// site_calibration.toml as config/ reads it, whole: the default loads; intrinsics inline or as a
// file; display and actuator fields; missing and malformed fields name file, line and field.
// (tests/calibration/site_calibration_test.cpp: the files it names, the live camera, the age.)
#include "kobito/config/site_calibration_def.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "kobito/config/data_dir.hpp"
#include "site_file.hpp"

namespace kobito {
namespace {

using namespace std::chrono;

using test_support::SiteFile;

TEST(SiteCalibrationDef, DefaultLoads) {
  auto site = LoadSiteCalibrationDef(DefaultSiteCalibrationFile());
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->site, "default (synthetic scene)");
  EXPECT_EQ(site->date, sys_days(year(2025) / 1 / 1));
  EXPECT_EQ(site->camera_identity.card, "synthetic");
  EXPECT_EQ(site->image_size_px, glm::ivec2(1280, 720));
  EXPECT_FALSE(site->intrinsics);
  EXPECT_EQ(site->intrinsics_file, DefaultDataDir() / "tracking/camera.toml");
  EXPECT_EQ(site->can_layout_file, DefaultDataDir() / "tracking/can_tags.toml");
  EXPECT_EQ(site->display.mapping.fill, DisplayMapping::Fill::kFit);
  EXPECT_FALSE(site->display.latency_ms);
  EXPECT_FALSE(site->actuator);
}

TEST(SiteCalibrationDef, InlineIntrinsics) {
  SiteFile f({{"intrinsics_file = \"tracking/camera.toml\"",
               "[camera.intrinsics]\nwidth_px = 1280\nheight_px = 720\nfx_px = 900.0\nfy_px = "
               "901.0\ncx_px = 640.0\ncy_px = 360.0\ndistortion = [0.0, 0.0, 0.0, 0.0, 0.0]"}});
  auto site = LoadSiteCalibrationDef(f.path());
  ASSERT_TRUE(site) << site.error().message();
  ASSERT_TRUE(site->intrinsics);
  EXPECT_EQ(site->intrinsics->fy_px, 901.0);
  EXPECT_TRUE(site->intrinsics_file.empty());
}

TEST(SiteCalibrationDef, MissingAndMalformedFieldsNameFileLineAndField) {
  {
    SiteFile f({{"serial = \"\"", ""}});
    auto site = LoadSiteCalibrationDef(f.path());
    ASSERT_FALSE(site);
    EXPECT_EQ(site.error().message(), fmt::format("{}:{}: camera: missing field 'serial'",
                                                  f.path().string(), f.LineOf("[camera]")));
  }
  {
    SiteFile f({{"date = \"2025-01-01\"", "date = \"2025-02-30\""}});
    auto site = LoadSiteCalibrationDef(f.path());
    ASSERT_FALSE(site);
    EXPECT_EQ(site.error().message(),
              fmt::format("{}:{}: date: '2025-02-30' is not a date written YYYY-MM-DD",
                          f.path().string(), f.LineOf("date =")));
  }
  {
    SiteFile f({{"mapping = \"fit\"", "mapping = \"homography\""}});
    auto site = LoadSiteCalibrationDef(f.path());
    ASSERT_FALSE(site);
    EXPECT_NE(site.error().message().find("display: missing field 'homography'"), std::string::npos)
        << site.error().message();
  }
  {
    SiteFile f({{"rotation_deg = 0", "rotation_deg = 45"}});
    auto site = LoadSiteCalibrationDef(f.path());
    ASSERT_FALSE(site);
    EXPECT_NE(site.error().message().find("display.rotation_deg: expected 0, 90, 180 or 270"),
              std::string::npos)
        << site.error().message();
  }
  {
    SiteFile f({{"[layouts]", "[camera.intrinsics]\nfx_px = 1.0\n[layouts]"}});
    auto site = LoadSiteCalibrationDef(f.path());
    ASSERT_FALSE(site);
    EXPECT_NE(site.error().message().find("camera.intrinsics_file: give the intrinsics either as a "
                                          "file (intrinsics_file = \"camera.yaml\") or inline "
                                          "([camera.intrinsics]), not both or neither"),
              std::string::npos)
        << site.error().message();
  }
}

TEST(SiteCalibrationDef, DisplayAndActuatorFields) {
  SiteFile f({{"mapping = \"fit\"",
               "mapping = \"homography\"\nhomography = [1.1, 0.0, 5.0, 0.0, 1.1, -3.0, 0.0, 0.0, "
               "1.0]\nlatency_ms = 83.5"},
              {"mirror = \"none\"", "mirror = \"horizontal\""},
              {"rotation_deg = 0", "rotation_deg = 180"},
              {"# [actuator]", "[actuator]\np = [0.1, -0.02, 0.0]\nq = [1.0, 0.0, 0.0, 0.0]\n#"}});
  auto site = LoadSiteCalibrationDef(f.path());
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->display.mapping.fill, DisplayMapping::Fill::kHomography);
  EXPECT_EQ(site->display.mapping.screen_from_image[2][0], 5.0);  // row 0, column 2 in the file
  EXPECT_EQ(site->display.latency_ms, 83.5);
  EXPECT_EQ(site->display.mapping.mirror, DisplayMapping::Mirror::kHorizontal);
  EXPECT_EQ(site->display.mapping.rotation_deg, 180);
  ASSERT_TRUE(site->actuator);
  EXPECT_EQ(site->actuator->T_table_stage.p, glm::dvec3(0.1, -0.02, 0.0));
}

}  // namespace
}  // namespace kobito
