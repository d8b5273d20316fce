// The character AI as pure functions: posture transitions at their thresholds, the behaviour's
// choice of action, and the forces of eq. (3)-(8) in newtons and newton-metres.
#include "kobito/sim/character_ai.hpp"

#include <glm/geometric.hpp>

#include "sim_fixture.hpp"

namespace kobito::sim {
namespace {

const CharacterDef& Def() { return DefaultData::Get().character; }

BodyState Tilted(double pitch_deg, double roll_deg = 0.0, double yaw_deg = 0.0) {
  return {
      .q = FromTilt(
          {.pitch_rad = pitch_deg * kDeg, .roll_rad = roll_deg * kDeg, .yaw_rad = yaw_deg * kDeg})};
}

Perception CanAt(double x, double z) {
  return {.has_target = true, .target_m = {x, 0.04, z}, .table_half_size_m = {0.6, 0.4}};
}

Posture After(Posture from, const BodyState& b, double dt = 1.0 / 60) {
  AiState ai{.posture = from};
  Decide(Def(), Behaviour::kStand, b, {}, dt, ai);
  return ai.posture;
}

TEST(Posture, NormalLosesBalancePast10DegreesOfPitch) {
  EXPECT_EQ(After(Posture::kNormal, Tilted(9.0)), Posture::kNormal);
  EXPECT_EQ(After(Posture::kNormal, Tilted(11.0)), Posture::kBalance);
  EXPECT_EQ(After(Posture::kNormal, Tilted(-11.0)), Posture::kBalance);
}

TEST(Posture, FallingPastTheFallAnglesSettles) {
  EXPECT_EQ(After(Posture::kNormal, Tilted(30.0)), Posture::kSettle);
  EXPECT_EQ(After(Posture::kBalance, Tilted(-30.0)), Posture::kSettle);
  EXPECT_EQ(After(Posture::kNormal, Tilted(0.0, 30.0)), Posture::kSettle);
}

TEST(Posture, BalanceRecoversWhenUprightStillAndSlow) {
  EXPECT_EQ(After(Posture::kBalance, Tilted(2.0)), Posture::kNormal);
  BodyState spinning = Tilted(2.0);
  spinning.w_rad_s = {3.0, 0.0, 0.0};
  EXPECT_EQ(After(Posture::kBalance, spinning), Posture::kBalance);
  // Still sliding (5 cm/s): friction would tip it again in normal, so it keeps balancing.
  BodyState sliding = Tilted(2.0);
  sliding.v_m_s = {0.0, 0.0, 0.05};
  EXPECT_EQ(After(Posture::kBalance, sliding), Posture::kBalance);
}

TEST(Posture, SettledOnItsFrontStandsUpAfterRestingLongEnough) {
  AiState ai{.posture = Posture::kSettle};
  const BodyState lying = Tilted(90.0);
  for (int i = 0; i < 17; ++i) Decide(Def(), Behaviour::kStand, lying, {}, 1.0 / 60, ai);  // 0.28 s
  EXPECT_EQ(ai.posture, Posture::kSettle);
  for (int i = 0; i < 2; ++i) Decide(Def(), Behaviour::kStand, lying, {}, 1.0 / 60, ai);
  EXPECT_EQ(ai.posture, Posture::kStandup);
  EXPECT_EQ(ai.action, Action::kStandup);
}

TEST(Posture, LyingOnASideDoesNotStandUp) {
  AiState ai{.posture = Posture::kSettle};
  for (int i = 0; i < 120; ++i)
    Decide(Def(), Behaviour::kStand, Tilted(0.0, 80.0), {}, 1.0 / 60, ai);
  EXPECT_EQ(ai.posture, Posture::kSettle);
}

// Resting at 40 degrees of roll on the floor shape's facet between sole and side peak, which
// holds a body of this size: it stands up (rolling back), rather than waiting there for ever.
TEST(Posture, LeaningOnASideFacetStandsUp) {
  AiState ai{.posture = Posture::kSettle};
  for (int i = 0; i < 19; ++i)
    Decide(Def(), Behaviour::kStand, Tilted(0.0, 40.0), {}, 1.0 / 60, ai);
  EXPECT_EQ(ai.posture, Posture::kStandup);
  const Wrench u = Control(Def(), Tilted(0.0, 40.0), {}, ai);
  EXPECT_LT(u.torque_nm.z, 0.0) << "tilted to its right (+z roll), it is turned back (-z)";
}

TEST(Posture, StandUpTimesOutIntoSettleToRetry) {
  AiState ai{.posture = Posture::kStandup};
  for (int i = 0; i < 3 * 60 + 2; ++i)
    Decide(Def(), Behaviour::kStand, Tilted(50.0, 0.0), {}, 1.0 / 60, ai);
  EXPECT_EQ(ai.posture, Posture::kSettle);
}

Action Choose(const BodyState& b, const Perception& p, Action previous = Action::kIdle) {
  AiState ai{.action = previous};
  Decide(Def(), Behaviour::kSeekCan, b, p, 1.0 / 60, ai);
  return ai.action;
}

TEST(Behaviour, TurnsTowardsTheCan) {
  // Facing +z; +x is the Kobito's left.
  EXPECT_EQ(Choose(Tilted(0), CanAt(0.3, 0.0)), Action::kTurnLeft);
  EXPECT_EQ(Choose(Tilted(0), CanAt(-0.3, 0.0)), Action::kTurnRight);
  EXPECT_EQ(Choose(Tilted(0), CanAt(0.0, -0.3)),
            Action::kTurnLeft);  // behind: either way, consistently
}

TEST(Behaviour, TurningHasHysteresis) {
  const Perception ahead_12deg = CanAt(std::sin(12 * kDeg) * 0.2, std::cos(12 * kDeg) * 0.2);
  EXPECT_EQ(Choose(Tilted(0), ahead_12deg, Action::kWalk), Action::kWalk);
  EXPECT_EQ(Choose(Tilted(0), ahead_12deg, Action::kTurnLeft), Action::kTurnLeft);
}

TEST(Behaviour, RunsWhenFarWalksWhenNear) {
  EXPECT_EQ(Choose(Tilted(0), CanAt(0.0, 0.5)), Action::kRun);
  EXPECT_EQ(Choose(Tilted(0), CanAt(0.0, 0.2)), Action::kWalk);
  EXPECT_EQ(Choose(Tilted(0), CanAt(0.0, 0.25), Action::kRun), Action::kRun);
}

TEST(Behaviour, PushesWhenTouchingAndFacingTheCan) {
  Perception p = CanAt(0.0, 0.06);
  p.touching_can = true;
  EXPECT_EQ(Choose(Tilted(0), p), Action::kPush);
  p.target_m = {0.06, 0.04, 0.0};  // touching, but the can is 90 degrees to the left
  EXPECT_EQ(Choose(Tilted(0), p), Action::kTurnLeft);
}

TEST(Behaviour, TurnsBackFromTheTableEdge) {
  BodyState near_edge = Tilted(0.0, 0.0, 90.0);  // facing +x
  near_edge.p_m = {0.52, 0.0, 0.0};              // 8 cm from the edge at x = 0.6
  EXPECT_NE(Choose(near_edge, CanAt(0.59, 0.0)), Action::kWalk);
  EXPECT_NE(Choose(near_edge, CanAt(0.59, 0.0)), Action::kRun);
}

TEST(Behaviour, NoMovementOutsideTheNormalPosture) {
  AiState ai{.posture = Posture::kBalance};
  Decide(Def(), Behaviour::kSeekCan, Tilted(10.0), CanAt(0.0, 0.3), 1.0 / 60, ai);
  EXPECT_EQ(ai.action, Action::kIdle);
}

TEST(Control, NormalPostureTorqueRightsAForwardTilt) {
  const BodyState b = Tilted(10.0);
  Wrench u = Control(Def(), b, {}, {.posture = Posture::kNormal, .action = Action::kIdle});
  // -k theta ex: 75 model units (x 2.5e-5 N m) per rad * 10 deg about the body's left axis.
  EXPECT_NEAR(u.torque_nm.x, -75 * 2.5e-5 * 10 * kDeg, 1e-12);
  EXPECT_EQ(glm::length(u.force_n), 0.0);
}

TEST(Control, StandUpTorqueRightsAFaceDownBody) {
  Wrench u =
      Control(Def(), Tilted(90.0), {}, {.posture = Posture::kStandup, .action = Action::kStandup});
  EXPECT_NEAR(glm::length(u.torque_nm), 200 * 2.5e-5 * 90 * kDeg, 1e-12);  // 200 model units
  EXPECT_LT(u.torque_nm.x, 0.0);  // ex of a face-down body is still +x: rotate back up
}

TEST(Control, SettleDampsVelocityOnTheTableOnly) {
  BodyState b = Tilted(90.0);
  b.v_m_s = {0.1, -0.2, 0.0};
  Wrench lying = Control(Def(), b, {.on_table = true}, {.posture = Posture::kSettle});
  // 70 force units (0.5 mN) per length unit / s (0.05 m/s): 0.7 N s/m.
  EXPECT_NEAR(lying.force_n.x, -0.7 * 0.1, 1e-12);
  EXPECT_NEAR(lying.force_n.y, 0.7 * 0.2, 1e-12);
  Wrench flying = Control(Def(), b, {.on_table = false}, {.posture = Posture::kSettle});
  EXPECT_EQ(glm::length(flying.force_n), 0.0);
}

TEST(Control, BalancePushesTheFeetTowardsTheTilt) {
  Wrench u = Control(Def(), Tilted(10.0), {}, {.posture = Posture::kBalance});
  // 456.9 force units (0.5 mN) per rad, along the tilted ez.
  EXPECT_NEAR(u.force_n.z, 456.9 * 5e-4 * 10 * kDeg * std::cos(10 * kDeg), 1e-9);
  EXPECT_GT(u.force_n.z, 0.0);
}

TEST(Control, WalkForceSaturatesAtF0) {
  Wrench u =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kWalk});
  EXPECT_NEAR(glm::length(u.force_n), 12 * 5e-4, 1e-12);  // Kpf v0 = 8 x 3 = 24 units > F0 = 12
  EXPECT_GT(u.force_n.z, 0.0);
}

TEST(Control, PushForceAppliedHighCancelsTheBackwardTip) {
  Wrench walk =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kWalk});
  Wrench push =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kPush});
  EXPECT_NEAR(glm::length(push.force_n), 24 * 5e-4, 1e-12);
  // At the feet the forward force tips the body back (-x torque); a quarter below the top, forward.
  EXPECT_LT(walk.torque_nm.x, 0.0);
  EXPECT_GT(push.torque_nm.x, 0.0);
}

TEST(Control, TurnTorqueSaturatesAtN0) {
  Wrench u =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kTurnLeft});
  EXPECT_NEAR(u.torque_nm.y, 12 * 2.5e-5, 1e-12);  // N0 = 12 torque units
}

}  // namespace
}  // namespace kobito::sim
