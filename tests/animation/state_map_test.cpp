// F, the map from a rigid body's state to K (shared/METHOD.md eq. 2): hand-computed cases and a
// round trip through rotations built from (theta_x, theta_z, theta_y).
#include "kobito/animation/state_map.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace kobito::animation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const glm::dvec3 kX(1, 0, 0), kY(0, 1, 0), kZAxis(0, 0, 1);

TEST(StateToK, WalkingStraightAdvancesThePhaseAtSpeedOverStride) {
  // Heading 30 degrees off the table's z axis, walking forwards at 0.15 m/s for 1 s at 60 Hz.
  const glm::dquat q = glm::angleAxis(30 * kDeg, kY);
  const glm::dvec3 v = q * glm::dvec3(0, 0, 0.15);
  GaitPhase g;
  for (int i = 0; i < 60; ++i) AdvanceGait(g, q, v, {}, 1.0 / 60, 0.024, 0.0);
  // 0.15 m / 0.024 m = 6.25 cycles: the phase is the fractional part.
  EXPECT_NEAR(g.z, 0.25, 1e-9);
  EXPECT_NEAR(g.x, 0.0, 1e-12);
  const KPoint k = StateToK(g, q);
  EXPECT_NEAR(k[kZ], 0.25, 1e-9);
  EXPECT_NEAR(k[kThetaX], 0.0, 1e-12);
  EXPECT_NEAR(k[kThetaZ], 0.0, 1e-12);
}

TEST(StateToK, SidestepsAdvanceXAndBackingUpRunsThePhaseBackwards) {
  const glm::dquat q(1, 0, 0, 0);
  GaitPhase left, back;
  AdvanceGait(left, q, glm::dvec3(0.012, 0, 0), {}, 0.5, 0.024,
              0.0);  // 6 mm to its left: 1/4 cycle
  EXPECT_NEAR(left.x, 0.25, 1e-12);
  EXPECT_NEAR(left.z, 0.0, 1e-12);
  AdvanceGait(back, q, glm::dvec3(0, 0, -0.012), {}, 0.5, 0.024, 0.0);  // 6 mm backwards
  EXPECT_NEAR(back.z, 0.75, 1e-12);
}

TEST(StateToK, VerticalMotionDoesNotWalk) {
  GaitPhase g;
  AdvanceGait(g, glm::dquat(1, 0, 0, 0), glm::dvec3(0, -1.0, 0), {}, 0.1, 0.024, 0.0);
  EXPECT_EQ(g.x, 0.0);
  EXPECT_EQ(g.z, 0.0);
}

TEST(StateToK, PurePitchAndPureRoll) {
  const KPoint pitch = StateToK({}, glm::angleAxis(30 * kDeg, kX));
  EXPECT_NEAR(pitch[kThetaX] / kDeg, 30.0, 1e-9);
  EXPECT_NEAR(pitch[kThetaZ] / kDeg, 0.0, 1e-9);
  const KPoint roll = StateToK({}, glm::angleAxis(30 * kDeg, kZAxis));
  EXPECT_NEAR(roll[kThetaX] / kDeg, 0.0, 1e-9);
  EXPECT_NEAR(roll[kThetaZ] / kDeg, 30.0, 1e-9);
  // Heading does not change either: the same pitch facing the other way.
  const KPoint turned =
      StateToK({}, glm::angleAxis(120 * kDeg, kY) * glm::angleAxis(30 * kDeg, kX));
  EXPECT_NEAR(turned[kThetaX] / kDeg, 30.0, 1e-9);
}

TEST(StateToK, RoundTripsRotationsBuiltFromRandomAngles) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pitch(-179, 179), roll(-89, 89), yaw(-180, 180);
  for (int i = 0; i < 2000; ++i) {
    const double tx = pitch(rng), tz = roll(rng), ty = yaw(rng);
    // R = Roty(ty) Rotz(tz) Rotx(tx), column vectors (METHOD.md eq. 2).
    const glm::dquat q = glm::angleAxis(ty * kDeg, kY) * glm::angleAxis(tz * kDeg, kZAxis) *
                         glm::angleAxis(tx * kDeg, kX);
    const KPoint k = StateToK({}, q);
    EXPECT_NEAR(k[kThetaX] / kDeg, tx, 1e-7);
    EXPECT_NEAR(k[kThetaZ] / kDeg, tz, 1e-7);
  }
}

}  // namespace
}  // namespace kobito::animation
