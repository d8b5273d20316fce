// scenarios.toml: the default's scenarios load; an unknown name lists the known ones.
#include "kobito/config/scenarios_def.hpp"

#include <gtest/gtest.h>

#include "kobito/config/data_dir.hpp"

namespace kobito {
namespace {

TEST(ScenariosDef, DefaultLoads) {
  auto scenarios = LoadScenarioSet(DefaultDataDir() / "scenarios.toml");
  ASSERT_TRUE(scenarios) << scenarios.error().message();
  for (const char* name : {"push", "poke-front", "poke-back", "poke-left", "poke-right",
                           "upside-down", "trio", "crowd", "stand"})
    EXPECT_TRUE(scenarios->Find(name)) << name;
}

TEST(ScenariosDef, UnknownScenarioListsTheKnownOnes) {
  auto s = LoadScenarioSet(DefaultDataDir() / "scenarios.toml");
  ASSERT_TRUE(s);
  auto f = s->Find("dance");
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().what.find("unknown scenario 'dance' (known: stand, push,"),
            std::string::npos);
}
}  // namespace
}  // namespace kobito
