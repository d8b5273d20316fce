// The site calibration file as calibration/ reads it: the default loads and applies, intrinsics
// from OpenCV YAML or inline, and clear errors for sizes that do not match, another camera, stale
// dates (the file's own fields: tests/config/site_calibration_def_test.cpp).
#include "kobito/calibration/site_calibration.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <regex>

#include "../config/site_file.hpp"
#include "../tracking/fixture.hpp"

namespace kobito::calibration {
namespace {

using namespace std::chrono;

using test_support::SiteFile;

SiteExpectations On(int y, unsigned m, unsigned d) {
  SiteExpectations e;
  e.today = sys_days(year_month_day{year(y), month(m), day(d)});
  return e;
}

TEST(SiteCalibration, DefaultFileLoadsAndGivesTheTrackerItsCameraAndLayouts) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  auto site = LoadSiteCalibration(DefaultSiteCalibrationFile(), {});
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_TRUE(site->warnings.empty()) << site->warnings.front();
  EXPECT_EQ(site->camera.width_px, 1280);
  EXPECT_EQ(site->camera.fx_px, d.tracking.camera.fx_px);
  EXPECT_EQ(site->camera_identity.card, "synthetic");
  EXPECT_EQ(site->can.tags.size(), d.tracking.can.tags.size());
  EXPECT_EQ(site->display.mapping.fill, DisplayMapping::Fill::kFit);
  EXPECT_FALSE(site->display.latency_ms);
  EXPECT_FALSE(site->actuator);
  tracking::TrackingConfig def = d.tracking;
  def.camera.fx_px = 1;
  def.table.tags.pop_back();
  ASSERT_TRUE(ApplyTo(*site, def));
  EXPECT_EQ(def.camera.fx_px, d.tracking.camera.fx_px);
  EXPECT_EQ(def.table.tags.size(), d.tracking.table.tags.size());
}

TEST(SiteCalibration, IntrinsicsFromOpenCvYaml) {
  SiteFile f({{"intrinsics_file = \"tracking/camera.toml\"", "intrinsics_file = \"cam.yaml\""},
              {"image_size_px = [1280, 720]", "image_size_px = [1920, 1080]"}});
  {
    cv::FileStorage fs((f.dir() / "cam.yaml").string(), cv::FileStorage::WRITE);
    fs << "image_width" << 1920 << "image_height" << 1080;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(1400.5, 0, 960.25, 0, 1401.5, 541.75, 0, 0, 1));
    fs << "distortion_coefficients"
       << cv::Mat(cv::Matx<double, 5, 1>(-0.1, 0.05, 0.001, -0.002, 0.01));
  }
  auto site = LoadSiteCalibration(f.path(), {});
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->camera.width_px, 1920);
  EXPECT_EQ(site->camera.height_px, 1080);
  EXPECT_EQ(site->camera.fx_px, 1400.5);
  EXPECT_EQ(site->camera.fy_px, 1401.5);
  EXPECT_EQ(site->camera.cx_px, 960.25);
  EXPECT_EQ(site->camera.cy_px, 541.75);
  EXPECT_EQ(site->camera.distortion, (std::array<double, 5>{-0.1, 0.05, 0.001, -0.002, 0.01}));
  EXPECT_EQ(site->intrinsics_source, (f.dir() / "cam.yaml").string());

  {  // A rational model's extra coefficients cannot be represented.
    cv::FileStorage fs((f.dir() / "cam.yaml").string(), cv::FileStorage::WRITE);
    fs << "image_width" << 1920 << "image_height" << 1080;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(1400, 0, 960, 0, 1400, 540, 0, 0, 1));
    fs << "distortion_coefficients"
       << cv::Mat(cv::Matx<double, 8, 1>(-0.1, 0.05, 0, 0, 0.01, 0.2, 0, 0));
  }
  auto rational = LoadSiteCalibration(f.path(), {});
  ASSERT_FALSE(rational);
  EXPECT_EQ(rational.error().message(),
            (f.dir() / "cam.yaml").string() +
                ": distortion_coefficients: coefficient 6 is 0.2 but this runtime's model has only "
                "k1, k2, p1, p2, k3 (calibrate without the rational or thin-prism model)");
}

TEST(SiteCalibration, InlineIntrinsics) {
  SiteFile f({{"intrinsics_file = \"tracking/camera.toml\"",
               "[camera.intrinsics]\nwidth_px = 1280\nheight_px = 720\nfx_px = 900.0\nfy_px = "
               "901.0\ncx_px = 640.0\ncy_px = 360.0\ndistortion = [0.0, 0.0, 0.0, 0.0, 0.0]"}});
  auto site = LoadSiteCalibration(f.path(), {});
  ASSERT_TRUE(site) << site.error().message();
  EXPECT_EQ(site->camera.fy_px, 901.0);
  EXPECT_EQ(site->intrinsics_source, "inline");
}

TEST(SiteCalibration, ImageSizeMustMatchTheIntrinsicsAndTheCameraInUse) {
  {
    SiteFile f({{"image_size_px = [1280, 720]", "image_size_px = [1920, 1080]"}});
    auto site = LoadSiteCalibration(f.path(), {});
    ASSERT_FALSE(site);
    EXPECT_EQ(
        site.error().message(),
        fmt::format("{}:{}: camera.image_size_px: 1920x1080 but the intrinsics ({}) are for "
                    "1280x720: they must be from a calibration at the size the camera runs at",
                    f.path().string(), f.LineOf("image_size_px"),
                    (f.dir() / "tracking/camera.toml").string()));
  }
  SiteFile f;
  SiteExpectations live;
  live.camera_size_px = glm::ivec2(640, 480);
  auto site = LoadSiteCalibration(f.path(), live);
  ASSERT_FALSE(site);
  EXPECT_EQ(site.error().message(),
            fmt::format("{}:{}: camera.image_size_px: calibrated at 1280x720 but the camera in use "
                        "delivers 640x480: set the camera to 1280x720, or calibrate it at 640x480 "
                        "(kobito calibrate camera)",
                        f.path().string(), f.LineOf("image_size_px")));
  live.camera_size_px = glm::ivec2(1280, 720);
  EXPECT_TRUE(LoadSiteCalibration(f.path(), live));
}

TEST(SiteCalibration, AnotherCameraIsRefusedAndAnUnknownOneWarned) {
  SiteFile f({{"card = \"synthetic\"", "card = \"HD Pro Webcam C920\""},
              {"serial = \"\"", "serial = \"A1B2\""}});
  SiteExpectations live;
  live.camera = CameraIdentity{"HD Pro Webcam C920", "A1B2"};
  EXPECT_TRUE(LoadSiteCalibration(f.path(), live));
  live.camera = CameraIdentity{"HD Pro Webcam C920", "Z9"};
  auto other = LoadSiteCalibration(f.path(), live);
  ASSERT_FALSE(other);
  EXPECT_EQ(other.error().message(),
            fmt::format("{}:{}: camera.card: calibrated with camera 'HD Pro Webcam C920' (serial "
                        "A1B2) but the camera in use is 'HD Pro Webcam C920' (serial Z9): the "
                        "intrinsics do not apply; calibrate this camera (kobito calibrate camera) "
                        "and update the file",
                        f.path().string(), f.LineOf("card =")));
  live.camera = CameraIdentity{"USB2.0 Camera", ""};
  EXPECT_FALSE(LoadSiteCalibration(f.path(), live));

  SiteFile unknown({{"card = \"synthetic\"", "card = \"\""}});
  auto site = LoadSiteCalibration(unknown.path(), live);
  ASSERT_TRUE(site) << site.error().message();
  ASSERT_EQ(site->warnings.size(), 1u);
  EXPECT_EQ(site->warnings[0],
            fmt::format("{}:{}: camera.card: no camera identity recorded: cannot tell whether "
                        "this calibration is of the camera in use",
                        unknown.path().string(), unknown.LineOf("card =")));
}

TEST(SiteCalibration, OldCalibrationIsStaleAndAFutureDateAnError) {
  SiteFile f({{"max_age_days = 0", "max_age_days = 90"}});
  auto fresh = LoadSiteCalibration(f.path(), On(2025, 3, 31));
  ASSERT_TRUE(fresh) << fresh.error().message();
  EXPECT_TRUE(fresh->warnings.empty());
  auto old = LoadSiteCalibration(f.path(), On(2025, 4, 2));
  ASSERT_TRUE(old) << old.error().message();
  ASSERT_EQ(old->warnings.size(), 1u);
  EXPECT_EQ(old->warnings[0],
            fmt::format("{}:{}: date: stale: calibrated 91 days ago (max_age_days = 90); check "
                        "the camera and layouts and recalibrate what moved",
                        f.path().string(), f.LineOf("date =")));
  auto future = LoadSiteCalibration(f.path(), On(2024, 12, 31));
  ASSERT_FALSE(future);
  EXPECT_EQ(future.error().message(),
            fmt::format("{}:{}: date: 2025-01-01 is in the future (today is 2024-12-31): a typo "
                        "or a wrong clock",
                        f.path().string(), f.LineOf("date =")));
}

TEST(SiteCalibration, LayoutsSharingATagAreRefusedWhenApplied) {
  SiteFile f({{"table = \"tracking/table_tags.toml\"", "table = \"tracking/can_tags.toml\""}});
  auto site = LoadSiteCalibration(f.path(), {});
  ASSERT_TRUE(site) << site.error().message();
  tracking::TrackingConfig def = tracking::LoadDefaultData().tracking;
  const double fx = def.camera.fx_px;
  auto applied = ApplyTo(*site, def);
  ASSERT_FALSE(applied);
  EXPECT_EQ(applied.error().message(),
            f.path().string() + ": tag 0 is in both the table and the can layout");
  EXPECT_EQ(def.camera.fx_px, fx);
}

}  // namespace
}  // namespace kobito::calibration
