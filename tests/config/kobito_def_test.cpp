// kobito.toml: the default loads and converts the paper's model units; a user's file inherits what
// it leaves out; bad constants and shapes are refused naming file and field.
#include "kobito/config/kobito_def.hpp"

#include <gtest/gtest.h>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(KobitoDef, DefaultLoads) {
  auto kobito = LoadCharacterDef(DefaultCharacterFile());
  ASSERT_TRUE(kobito) << kobito.error().message();
  EXPECT_DOUBLE_EQ(kobito->mass_kg, 0.04);  // paper: 4.0 model units x 0.01 kg
  EXPECT_EQ(kobito->units.length_m, 0.05);
}

TEST(KobitoDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultCharacterFile(), LoadCharacterDef);
}

// The constants are written in the paper's model units and converted once: on its time scale
// (time unit 1 s, length unit 0.05 m) gravity is 0.49 m/s^2 and Table 2's walk (v0 3, F0 12)
// is 0.15 m/s and 6 mN; dynamic similarity (time unit sqrt(0.05) s) keeps real gravity.
TEST(KobitoDef, ModelUnitsConvertOnThePapersTimeScaleAndUnderDynamicSimilarity) {
  auto paper = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(paper) << paper.error().message();
  EXPECT_NEAR(paper->gravity_m_s2.y, -0.49, 1e-12);
  EXPECT_NEAR(paper->walk.v0_m_s, 0.15, 1e-12);
  EXPECT_NEAR(paper->walk.f0_n, 0.006, 1e-12);
  EXPECT_NEAR(paper->turn_left.w0_rad_s, 3.0, 1e-12);
  EXPECT_NEAR(paper->inertia_kg_m2.x, 2.5e-5, 1e-15);
  EXPECT_NEAR(paper->posture.standup_stiffness_nm_per_rad, 200.0 * 2.5e-5, 1e-12);
  auto similar = LoadCharacterDef(
      test_support::EditedDefault("kobito.toml", "time_s = 1.0", "time_s = 0.2236068"));
  ASSERT_TRUE(similar) << similar.error().message();
  EXPECT_NEAR(similar->gravity_m_s2.y, -9.8, 1e-6);
  EXPECT_NEAR(similar->walk.v0_m_s, 0.15 / 0.2236068, 1e-6);
  EXPECT_NEAR(similar->walk.f0_n, 0.006 / 0.05, 1e-6);
  EXPECT_NEAR(similar->transitions.balance_timeout_s,
              paper->transitions.balance_timeout_s * 0.2236068, 1e-9);
}

TEST(KobitoDef, EquationFourOperatorIsPlusOrMinus) {
  auto k = LoadCharacterDef(test_support::EditedDefault(
      "kobito.toml", "balance_velocity_operator = \"[+-]\"", "balance_velocity_operator = \"*\""));
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("control.posture.balance_velocity_operator"), std::string::npos)
      << k.error().message();
  EXPECT_EQ(k.error().what, "must be \"+\" or \"-\" (got \"*\")");
}

TEST(KobitoDef, NegativeMassNamesFileAndField) {
  auto path = test_support::EditedDefault("kobito.toml", "mass = 4.0", "mass = -4.0");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("/kobito.toml:"), std::string::npos);
  EXPECT_NE(k.error().where.find("body.mass"), std::string::npos);
  EXPECT_EQ(k.error().what, "must be > 0 and <= 1000 (got -4)");
}

TEST(KobitoDef, EmptyShapeIsRefused) {
  // The floor-contact shape's point list is renamed away and replaced by an empty one.
  auto path = test_support::EditedDefault(
      "kobito.toml", "(collides_with = \\[\"table\"\\]\\n)points_m", "$1points_m = []\nunused");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("shape.floor_contact.points_m"), std::string::npos);
  EXPECT_EQ(k.error().what, "a convex shape needs at least 4 points (got 0)");
}

TEST(KobitoDef, NonConvexShapeIsRefused) {
  // Pull one vertex of the can-contact shape into the middle of the body.
  auto path = test_support::EditedDefault("kobito.toml", "\\[ 0\\.016, 0\\.08, 0\\.022\\]",
                                          "[ 0.0, 0.04, 0.0]");
  auto k = LoadCharacterDef(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().where.find("shape.can_contact.points_m"), std::string::npos);
  EXPECT_EQ(k.error().what,
            "point 4 lies inside the hull of the others: the shape as written is not convex");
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
