// calibration/actuator_calibration.toml: the default loads; a user's file inherits what it leaves
// out; bad values name file, line and field.
#include "kobito/config/actuator_calibration_def.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(ActuatorCalibrationDef, DefaultLoads) {
  auto def = LoadActuatorCalibrationDef(DefaultActuatorCalibrationFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->grid_x, 3);
  EXPECT_EQ(def->grid_y, 3);
  EXPECT_EQ(def->grid_half_size_m, glm::dvec2(0.2, 0.25));
  EXPECT_EQ(def->approach_m, 0.015);
  EXPECT_EQ(def->stage_height_m, -0.02);
  EXPECT_TRUE(def->fit.mirrored);
  EXPECT_GE(def->grid_x * def->grid_y, def->fit.min_points);
}

TEST(ActuatorCalibrationDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultActuatorCalibrationFile(),
                                                    LoadActuatorCalibrationDef);
}

TEST(ActuatorCalibrationDef, GridPointsThatAreNotTwoWholeNumbersNameFileLineAndField) {
  auto def = LoadActuatorCalibrationDef(test_support::EditedDefault(
      "calibration/actuator_calibration.toml", R"(points = \[3, 3\])", "points = [3.5, 3]"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(
      def.error().message(),
      std::regex(R"(actuator_calibration\.toml:\d+: grid\.points: must be two whole numbers)")))
      << def.error().message();
}

}  // namespace
}  // namespace kobito
