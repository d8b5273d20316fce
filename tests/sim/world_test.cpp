// The Bullet world: partner-filtered shapes, kinematic cans, the table edge, resets.
#include "kobito/sim/world.hpp"

#include <cmath>

#include "kobito/sim/ragdoll_baseline.hpp"
#include "sim_fixture.hpp"

namespace kobito::sim {
namespace {

World MakeWorld() {
  const DefaultData& d = DefaultData::Get();
  auto w = World::Create(d.world, d.character);
  EXPECT_TRUE(w) << w.error().message();
  return std::move(*w);
}

Pose Facing(double x, double z, double yaw_deg) {
  return {{x, 0.0, z}, FromTilt({.yaw_rad = yaw_deg * kDeg})};
}

// An impulse through the centre of mass moves the body without turning it (J / m); the same
// impulse at the head also turns it forward, and one given over a duration adds up to the same.
TEST(World, PushAtAPointChangesVelocityAndSpinAsTheImpulseSays) {
  const DefaultData& d = DefaultData::Get();
  const double j = 0.002;  // N s: 5 cm/s on a 40 g Kobito
  auto pushed = [&](const glm::dvec3& at, double duration_s) {
    World w = MakeWorld();
    w.AddKobito(Facing(0.0, 0.0, 0.0), Behaviour::kLimp);
    for (int i = 0; i < 30; ++i) w.Tick();
    w.Push(0, {.at_body_m = at, .impulse_n_s = {0.0, 0.0, j}, .duration_s = duration_s});
    const int ticks = std::max(1, int(std::lround(duration_s * d.world.tick_hz)));
    for (int i = 0; i < ticks; ++i) w.Tick();
    return w.kobito(0);
  };
  const KobitoView centre = pushed(d.character.com_m, 0.0);
  EXPECT_NEAR(centre.v_m_s.z, j / d.character.mass_kg, 0.01);
  EXPECT_LT(std::abs(centre.w_rad_s.x), 0.3);
  const KobitoView head = pushed({0.0, 0.08, -0.012}, 0.0);
  EXPECT_GT(head.w_rad_s.x, 1.0) << "a push at the back of the head tips it forward (+x spin)";
  const KobitoView spread = pushed(d.character.com_m, 0.05);
  EXPECT_NEAR(spread.v_m_s.z, j / d.character.mass_kg, 0.015);
}

// Side by side 4.4 cm apart, the floor-contact shapes (5.4 cm wide) overlap but the can-contact
// shapes (3.2 cm) do not: Kobitos meet only through the latter, so neither moves.
TEST(World, KobitosMeetOnlyThroughTheirCanContactShapes) {
  World w = MakeWorld();
  w.AddKobito(Facing(-0.022, 0.0, 0.0), Behaviour::kStand);
  w.AddKobito(Facing(0.022, 0.0, 0.0), Behaviour::kStand);
  for (int i = 0; i < 120; ++i) w.Tick();
  EXPECT_NEAR(w.kobito(0).T_table_body.p.x, -0.022, 0.001);
  EXPECT_NEAR(w.kobito(1).T_table_body.p.x, 0.022, 0.001);
}

TEST(World, KobitosPlacedIntoEachOtherArePushedApart) {
  World w = MakeWorld();
  w.AddKobito(Facing(-0.012, 0.0, 0.0), Behaviour::kStand);
  w.AddKobito(Facing(0.012, 0.0, 0.0), Behaviour::kStand);
  for (int i = 0; i < 120; ++i) w.Tick();
  const double gap = w.kobito(1).T_table_body.p.x - w.kobito(0).T_table_body.p.x;
  EXPECT_GT(gap, 0.030);  // can-contact shapes are 32 mm wide
}

TEST(World, KinematicCanReachesItsTargetAndReportsItsVelocity) {
  World w = MakeWorld();
  w.AddCan({{0.0, 0.04, 0.0}, {1, 0, 0, 0}}, CanMode::kKinematic);
  w.SetCanTarget(0, {{0.01, 0.04, 0.0}, {1, 0, 0, 0}});  // 1 cm in one tick: 0.6 m/s
  w.Tick();
  EXPECT_NEAR(w.can(0).T_table_can.p.x, 0.01, 1e-6);
  EXPECT_NEAR(w.can(0).v_m_s.x, 0.01 * w.def().tick_hz, 1e-3);
}

TEST(World, DynamicCanRestsOnTheTable) {
  World w = MakeWorld();
  w.AddCan({{0.0, 0.06, 0.0}, {1, 0, 0, 0}}, CanMode::kDynamic);
  for (int i = 0; i < 120; ++i) w.Tick();
  EXPECT_NEAR(w.can(0).T_table_can.p.y, 0.04, 0.001);  // half of the 8 cm cube above the top
}

// The can sits beyond the safe margin at the table's edge; the Kobito seeks it for 30 s and
// never leaves the table.
TEST(World, KobitoDoesNotWalkOffTheTableEdge) {
  const DefaultData& d = DefaultData::Get();
  World w = MakeWorld();
  const double edge_x = d.world.table_size_m.x / 2;
  w.AddCan({{edge_x - 0.03, 0.04, 0.0}, {1, 0, 0, 0}}, CanMode::kKinematic);
  w.AddKobito(Facing(0.0, 0.0, 90.0), Behaviour::kSeekCan);
  double max_x = 0.0;
  for (int i = 0; i < 30 * d.world.tick_hz; ++i) {
    w.Tick();
    max_x = std::max(max_x, w.kobito(0).T_table_body.p.x);
  }
  EXPECT_LT(max_x, edge_x - 0.02) << "closest approach to the edge: " << (edge_x - max_x) * 1000
                                  << " mm";
  EXPECT_EQ(w.resets().kobitos, 0);
}

TEST(World, CanThatFallsOffTheTableIsPutBackAndCounted) {
  const DefaultData& d = DefaultData::Get();
  World w = MakeWorld();
  w.AddCan({{d.world.table_size_m.x, 0.04, 0.0}, {1, 0, 0, 0}},
           CanMode::kDynamic);  // off the table
  // Falling the 0.54 m to fallen_below_m takes 1.5 s in the Kobitos' gravity (0.49 m/s^2).
  for (int i = 0; i < int(2.5 * d.world.tick_hz); ++i) {
    w.Tick();
    ASSERT_GT(w.can(0).T_table_can.p.y, d.world.fallen_below_m);
  }
  EXPECT_GE(w.resets().cans, 1);
}

}  // namespace
}  // namespace kobito::sim

namespace kobito::sim {
namespace {

// The benchmark's baseline must be a ragdoll that works: standing on its motors, not a heap.
TEST(RagdollBaseline, StandsOnItsMotorsAndPins) {
  RagdollBaseline ragdolls(DefaultData::Get().world, DefaultData::Get().character.gravity_m_s2, 4,
                           0.15);
  EXPECT_EQ(ragdolls.body_count(), 44);
  EXPECT_EQ(ragdolls.joint_count(), 40);
  for (int i = 0; i < 120; ++i) ragdolls.Tick();
  for (int i = 0; i < 4; ++i)
    EXPECT_GT(ragdolls.head_height_m(i), 0.06) << "ragdoll " << i << " collapsed";
}

}  // namespace
}  // namespace kobito::sim
