// tracking/synthetic.toml: the default loads; a user's file inherits what it leaves out; bad
// values name file, line and field.
#include "kobito/config/synthetic_def.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(SyntheticDef, DefaultLoads) {
  auto def = LoadSyntheticSceneDef(DefaultSyntheticFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->seed, 1u);
  EXPECT_EQ(def->motion.fps, 30.0);
  EXPECT_EQ(def->look.table_grey, 170.0);
  EXPECT_NEAR(glm::length(def->look.light_dir), 1.0, 1e-12);
}

TEST(SyntheticDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultSyntheticFile(), LoadSyntheticSceneDef);
}

TEST(SyntheticDef, BlurRangeTheWrongWayRoundNamesFileAndField) {
  auto def = LoadSyntheticSceneDef(test_support::EditedDefault(
      "tracking/synthetic.toml", R"(blur_sigma_px = \[0.5, 1.1\])", "blur_sigma_px = [1.1, 0.5]"));
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("synthetic.toml:"), std::string::npos)
      << def.error().message();
  EXPECT_NE(def.error().message().find("look.blur_sigma_px: expected [min, max]"),
            std::string::npos)
      << def.error().message();
}

}  // namespace
}  // namespace kobito
