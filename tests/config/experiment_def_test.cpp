// experiment.toml: the default loads; a user's file inherits what it leaves out; bad values name
// file, line and field.
#include "kobito/config/experiment_def.hpp"

#include <gtest/gtest.h>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(ExperimentDef, DefaultLoads) {
  auto def = LoadExperimentDef(DefaultExperimentFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->heights, (std::vector<double>{0.2, 0.5, 0.85}));
  EXPECT_EQ(def->lateral.size(), 5u);
  EXPECT_EQ(def->second_strong, (std::vector<bool>{false, true}));
  EXPECT_EQ(def->timeout_s, 15.0);
  EXPECT_EQ(def->sheet.max_frames, 48);
}

TEST(ExperimentDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultExperimentFile(), LoadExperimentDef);
}

TEST(ExperimentDef, AnObservedIndexBeyondTheGridNamesFileAndField) {
  auto def = LoadExperimentDef(test_support::EditedDefault(
      "experiment.toml", R"(heights = \[0, 1, 2\])", "heights = [0, 1, 3]"));
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("experiment.toml:"), std::string::npos)
      << def.error().message();
  EXPECT_NE(def.error().message().find("observer.heights"), std::string::npos)
      << def.error().message();
}

}  // namespace
}  // namespace kobito
