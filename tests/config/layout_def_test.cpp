// calibration/layout.toml: the default loads; a user's file inherits what it leaves out; bad
// values name file, line and field.
#include "kobito/config/layout_def.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(LayoutDef, DefaultLoads) {
  auto def = LoadLayoutCalibrationDef(DefaultLayoutCalibrationFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->solver.huber_px, 1.0);
  EXPECT_EQ(def->solver.min_frames, 5);
  EXPECT_EQ(def->synthetic.frames, 24);
  EXPECT_EQ(def->synthetic.can_distance_m, 0.35);
  EXPECT_EQ(def->checks.max_change_mm, 10.0);
  EXPECT_EQ(def->checks.max_edge_error, 0.01);  // written in percent
}

TEST(LayoutDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultLayoutCalibrationFile(),
                                                    LoadLayoutCalibrationDef);
}

TEST(LayoutDef, AConsensusBeyondAQuarterTurnNamesFileLineAndField) {
  auto def = LoadLayoutCalibrationDef(test_support::EditedDefault(
      "calibration/layout.toml", R"(consensus_rad = [0-9.]+)", "consensus_rad = 2.0"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(def.error().message(),
                                std::regex(R"(layout\.toml:\d+: solver\.consensus_rad: )")))
      << def.error().message();
}

}  // namespace
}  // namespace kobito
