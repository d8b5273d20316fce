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

TEST(Posture, NormalLosesBalancePast15DegreesOfPitch) {
  EXPECT_EQ(After(Posture::kNormal, Tilted(14.0)), Posture::kNormal);
  EXPECT_EQ(After(Posture::kNormal, Tilted(16.0)), Posture::kBalance);
  EXPECT_EQ(After(Posture::kNormal, Tilted(-16.0)), Posture::kBalance);
}

TEST(Posture, FallingPastTheFallAnglesSettles) {
  EXPECT_EQ(After(Posture::kNormal, Tilted(30.0)), Posture::kSettle);
  EXPECT_EQ(After(Posture::kBalance, Tilted(-30.0)), Posture::kSettle);
  EXPECT_EQ(After(Posture::kNormal, Tilted(0.0, 30.0)), Posture::kSettle);
}

TEST(Posture, BalanceRecoversWhenUprightAndStill) {
  EXPECT_EQ(After(Posture::kBalance, Tilted(2.0)), Posture::kNormal);
  BodyState spinning = Tilted(2.0);
  spinning.w_rad_s = {3.0, 0.0, 0.0};
  EXPECT_EQ(After(Posture::kBalance, spinning), Posture::kBalance);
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
    Decide(Def(), Behaviour::kStand, Tilted(0.0, 60.0), {}, 1.0 / 60, ai);
  EXPECT_EQ(ai.posture, Posture::kSettle);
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
  // -k theta ex: 0.0375 N m/rad * 10 deg about the body's left axis, backwards.
  EXPECT_NEAR(u.torque_nm.x, -0.0375 * 10 * kDeg, 1e-9);
  EXPECT_EQ(glm::length(u.force_n), 0.0);
}

TEST(Control, StandUpTorqueRightsAFaceDownBody) {
  Wrench u =
      Control(Def(), Tilted(90.0), {}, {.posture = Posture::kStandup, .action = Action::kStandup});
  EXPECT_NEAR(glm::length(u.torque_nm), 0.1 * 90 * kDeg, 1e-9);  // 200 x 5e-4 N m/rad
  EXPECT_LT(u.torque_nm.x, 0.0);  // ex of a face-down body is still +x: rotate back up
}

TEST(Control, SettleDampsVelocityOnTheTableOnly) {
  BodyState b = Tilted(90.0);
  b.v_m_s = {0.1, -0.2, 0.0};
  Wrench lying = Control(Def(), b, {.on_table = true}, {.posture = Posture::kSettle});
  EXPECT_NEAR(lying.force_n.x, -3.130 * 0.1, 1e-9);
  EXPECT_NEAR(lying.force_n.y, 3.130 * 0.2, 1e-9);
  Wrench flying = Control(Def(), b, {.on_table = false}, {.posture = Posture::kSettle});
  EXPECT_EQ(glm::length(flying.force_n), 0.0);
}

TEST(Control, BalancePushesTheFeetTowardsTheTilt) {
  Wrench u = Control(Def(), Tilted(10.0), {}, {.posture = Posture::kBalance});
  EXPECT_NEAR(u.force_n.z, 4.569 * 10 * kDeg * std::cos(10 * kDeg), 1e-6);  // along the tilted ez
  EXPECT_GT(u.force_n.z, 0.0);
}

TEST(Control, WalkForceSaturatesAtF0) {
  Wrench u =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kWalk});
  EXPECT_NEAR(glm::length(u.force_n), 0.12, 1e-9);  // Kpf * 0.15 m/s = 0.24 N > F0
  EXPECT_GT(u.force_n.z, 0.0);
}

TEST(Control, PushForceAppliedHighCancelsTheBackwardTip) {
  Wrench walk =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kWalk});
  Wrench push =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kPush});
  EXPECT_NEAR(glm::length(push.force_n), 0.24, 1e-9);
  // At the feet the forward force tips the body back (-x torque); a quarter below the top, forward.
  EXPECT_LT(walk.torque_nm.x, 0.0);
  EXPECT_GT(push.torque_nm.x, 0.0);
}

TEST(Control, TurnTorqueSaturatesAtN0) {
  Wrench u =
      Control(Def(), Tilted(0.0), {}, {.posture = Posture::kNormal, .action = Action::kTurnLeft});
  EXPECT_NEAR(u.torque_nm.y, 0.006, 1e-9);
}

}  // namespace
}  // namespace kobito::sim
