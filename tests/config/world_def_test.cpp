// world.toml: the default loads; a user's file inherits what it leaves out; a coupling that
// contradicts the can is refused naming the field.
#include "kobito/config/world_def.hpp"

#include <gtest/gtest.h>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(WorldDef, DefaultLoads) {
  auto world = LoadWorldDef(DefaultWorldFile());
  ASSERT_TRUE(world) << world.error().message();
  EXPECT_EQ(world->tick_hz, 60);
  EXPECT_EQ(world->table_size_m, glm::dvec3(1.2, 0.03, 0.8));
  EXPECT_EQ(world->fallen_below_m, -0.5);
}

TEST(WorldDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultWorldFile(), LoadWorldDef);
}

TEST(WorldDef, CouplingFrictionThatGripsHarderWhenSlidingIsRefused) {
  auto path = test_support::EditedDefault("world.toml", "sliding_friction = [0-9.]+",
                                          "sliding_friction = 0.3");
  auto w = LoadWorldDef(path);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().where.find("coupling.sliding_friction"), std::string::npos)
      << w.error().message();
  EXPECT_EQ(w.error().what, "must be <= static_friction (a sliding can does not grip harder)");
}

TEST(WorldDef, CouplingLighterThanTheCanIsRefused) {
  auto path = test_support::EditedDefault("world.toml", "apparent_mass_kg = [0-9.]+",
                                          "apparent_mass_kg = 0.01");
  auto w = LoadWorldDef(path);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().where.find("coupling.apparent_mass_kg"), std::string::npos)
      << w.error().message();
  EXPECT_EQ(w.error().what, "must be >= can.mass_kg (the drive never lightens the can)");
}
}  // namespace
}  // namespace kobito
