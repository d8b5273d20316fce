// The default data loads, and bad data is refused with the file and field named.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "kobito/config/character_def.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/scenario_def.hpp"
#include "kobito/config/world_def.hpp"

namespace kobito {
namespace {

std::filesystem::path Data(const char* f) { return DefaultDataDir() / f; }

// Copies a default file with one regex replacement applied, into a temporary file.
std::filesystem::path Edited(const char* file, const std::string& pattern,
                             const std::string& repl) {
  std::ifstream in(Data(file));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string edited =
      std::regex_replace(text, std::regex(pattern), repl, std::regex_constants::format_first_only);
  EXPECT_NE(edited, text) << "pattern " << pattern << " not found in " << file;
  // One file per test: ctest runs tests in parallel processes.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  auto out = std::filesystem::temp_directory_path() / ("edited_" + test + "_" + file);
  std::ofstream(out) << edited;
  return out;
}

TEST(Defaults, LoadCleanly) {
  auto world = LoadWorldDef(Data("world.toml"));
  ASSERT_TRUE(world) << world.error().message();
  EXPECT_EQ(world->tick_hz, 60);
  auto kobito = LoadCharacterDef(Data("kobito.toml"));
  ASSERT_TRUE(kobito) << kobito.error().message();
  EXPECT_DOUBLE_EQ(kobito->mass_kg, 0.04);  // paper: 4.0 model units x 0.01 kg
  auto scenarios = LoadScenarioSet(Data("scenarios.toml"));
  ASSERT_TRUE(scenarios) << scenarios.error().message();
  for (const char* name : {"push", "poke-front", "poke-back", "poke-left", "poke-right",
                           "upside-down", "trio", "crowd", "stand"})
    EXPECT_TRUE(scenarios->Find(name)) << name;
}

// The constants are written in the paper's model units and converted once: on its time scale
// (time unit 1 s, length unit 0.05 m) gravity is 0.49 m/s^2 and Table 2's walk (v0 3, F0 12)
// is 0.15 m/s and 6 mN; dynamic similarity (time unit sqrt(0.05) s) keeps real gravity.
TEST(Defaults, ModelUnitsConvertOnThePapersTimeScaleAndUnderDynamicSimilarity) {
  auto paper = LoadCharacterDef(Data("kobito.toml"));
  ASSERT_TRUE(paper) << paper.error().message();
  EXPECT_NEAR(paper->gravity_m_s2.y, -0.49, 1e-12);
  EXPECT_NEAR(paper->walk.v0_m_s, 0.15, 1e-12);
  EXPECT_NEAR(paper->walk.f0_n, 0.006, 1e-12);
  EXPECT_NEAR(paper->turn_left.w0_rad_s, 3.0, 1e-12);
  EXPECT_NEAR(paper->inertia_kg_m2.x, 2.5e-5, 1e-15);
  EXPECT_NEAR(paper->posture.standup_stiffness_nm_per_rad, 200.0 * 2.5e-5, 1e-12);
  auto similar = LoadCharacterDef(Edited("kobito.toml", "time_s = 1.0", "time_s = 0.2236068"));
  ASSERT_TRUE(similar) << similar.error().message();
  EXPECT_NEAR(similar->gravity_m_s2.y, -9.8, 1e-6);
  EXPECT_NEAR(similar->walk.v0_m_s, 0.15 / 0.2236068, 1e-6);
  EXPECT_NEAR(similar->walk.f0_n, 0.006 / 0.05, 1e-6);
  EXPECT_NEAR(similar->transitions.balance_timeout_s,
              paper->transitions.balance_timeout_s * 0.2236068, 1e-9);
}

TEST(Defaults, EquationFourOperatorIsPlusOrMinus) {
  auto k = LoadCharacterDef(Edited("kobito.toml", "balance_velocity_operator = \"[+-]\"",
                                   "balance_velocity_operator = \"*\""));
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("control.posture.balance_velocity_operator"), std::string::npos)
      << k.error().message();
  EXPECT_EQ(k.error().what, "must be \"+\" or \"-\" (got \"*\")");
}

TEST(Defaults, NegativeMassNamesFileAndField) {
  auto path = Edited("kobito.toml", "mass = 4.0", "mass = -4.0");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("_kobito.toml:"), std::string::npos);
  EXPECT_NE(k.error().where.find("body.mass"), std::string::npos);
  EXPECT_EQ(k.error().what, "must be > 0 and <= 1000 (got -4)");
}

TEST(Defaults, CouplingFrictionThatGripsHarderWhenSlidingIsRefused) {
  auto path = Edited("world.toml", "sliding_friction = [0-9.]+", "sliding_friction = 0.3");
  auto w = LoadWorldDef(path);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().where.find("coupling.sliding_friction"), std::string::npos)
      << w.error().message();
  EXPECT_EQ(w.error().what, "must be <= static_friction (a sliding can does not grip harder)");
}

TEST(Defaults, CouplingLighterThanTheCanIsRefused) {
  auto path = Edited("world.toml", "apparent_mass_kg = [0-9.]+", "apparent_mass_kg = 0.01");
  auto w = LoadWorldDef(path);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().where.find("coupling.apparent_mass_kg"), std::string::npos)
      << w.error().message();
  EXPECT_EQ(w.error().what, "must be >= can.mass_kg (the drive never lightens the can)");
}

TEST(Defaults, MissingConstantNamesTheTable) {
  auto path = Edited("kobito.toml", "settle_damping = [0-9.]+", "");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("control.posture"), std::string::npos) << k.error().message();
  EXPECT_EQ(k.error().what, "missing field 'settle_damping'");
}

TEST(Defaults, EmptyShapeIsRefused) {
  // The floor-contact shape's point list is renamed away and replaced by an empty one.
  auto path = Edited("kobito.toml", "(collides_with = \\[\"table\"\\]\\n)points_m",
                     "$1points_m = []\nunused");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("shape.floor_contact.points_m"), std::string::npos);
  EXPECT_EQ(k.error().what, "a convex shape needs at least 4 points (got 0)");
}

TEST(Defaults, NonConvexShapeIsRefused) {
  // Pull one vertex of the can-contact shape into the middle of the body.
  auto path = Edited("kobito.toml", "\\[ 0\\.016, 0\\.08, 0\\.022\\]", "[ 0.0, 0.04, 0.0]");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("shape.can_contact.points_m"), std::string::npos);
  EXPECT_EQ(k.error().what,
            "point 4 lies inside the hull of the others: the shape as written is not convex");
}

TEST(Defaults, UnknownScenarioListsTheKnownOnes) {
  auto s = LoadScenarioSet(Data("scenarios.toml"));
  ASSERT_TRUE(s);
  auto f = s->Find("dance");
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().what.find("unknown scenario 'dance' (known: stand, push,"),
            std::string::npos);
}

TEST(ConvexHull, FlatPointsHaveNoVolume) {
  auto why = CheckConvexHull({{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {1, 0, 1}});
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, "the points lie in one plane: the shape has no volume");
}

TEST(ConvexHull, CubeIsConvex) {
  std::vector<glm::dvec3> cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  EXPECT_FALSE(CheckConvexHull(cube));
}

}  // namespace
}  // namespace kobito
