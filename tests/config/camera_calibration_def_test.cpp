// calibration/camera_calibration.toml: the default loads; a user's file inherits what it leaves
// out; bad values name file, line and field.
#include "kobito/config/camera_calibration_def.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <tuple>

#include "edited_copy.hpp"
#include "fallback.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito {
namespace {

TEST(CameraCalibrationDef, DefaultLoads) {
  auto def = LoadCameraCalibrationDef(DefaultCameraCalibrationFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->solve.min_views, 8);
  EXPECT_EQ(def->solve.max_rms_px, 1.5);
  EXPECT_EQ(def->edge_margin_px, 3.0);
  EXPECT_EQ(def->capture.min_sharpness, 250);
  EXPECT_EQ(def->capture.min_points, def->solve.min_points);  // [capture] takes [solve]'s
  EXPECT_EQ(def->synthetic.camera_file, DefaultDataDir() / "calibration" / "synthetic_camera.toml");
  EXPECT_EQ(def->synthetic.look.blur_sigma_px, glm::dvec2(0.4, 0.9));
}

TEST(CameraCalibrationDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  // The camera file resolves against the folder of the file naming it: compared apart.
  test_support::ExpectEveryKeyFallsBackToTheDefault(
      DefaultCameraCalibrationFile(), LoadCameraCalibrationDef, [](const CameraCalibrationDef& d) {
        return std::tie(d.edge_margin_px, d.solve, d.capture, d.synthetic.look, d.synthetic.seed,
                        d.synthetic.views, d.synthetic.frames_per_view);
      });
}

TEST(CameraCalibrationDef, TheSyntheticCameraIsNamedRelativeToTheFileNamingIt) {
  const auto file = test_support::EditedDefault("calibration/camera_calibration.toml",
                                                R"(camera = "synthetic_camera\.toml")",
                                                R"(camera = "mine.yaml")");
  auto def = LoadCameraCalibrationDef(file);
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->synthetic.camera_file, file.parent_path() / "mine.yaml");
}

TEST(CameraCalibrationDef, NearBelowFarNamesFileLineAndField) {
  auto def = LoadCameraCalibrationDef(test_support::EditedDefault(
      "calibration/camera_calibration.toml", R"(near_from = [0-9.]+)", "near_from = 0.4"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(
      def.error().message(),
      std::regex(R"(camera_calibration\.toml:\d+: capture\.near_from: must be above far_below)")))
      << def.error().message();
}

}  // namespace
}  // namespace kobito
