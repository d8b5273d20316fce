// Pitch and roll as METHOD.md defines them: signs from Table 1 and a round trip.
#include "kobito/config/tilt.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace kobito {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Tilt, PitchForwardDipsTheForwardAxis) {
  glm::dquat q = glm::angleAxis(30 * kDeg, glm::dvec3(1, 0, 0));
  EXPECT_LT((q * glm::dvec3(0, 0, 1)).y, 0.0);  // forward axis dips
  Tilt t = TiltOf(q);
  EXPECT_NEAR(t.pitch_rad, 30 * kDeg, 1e-12);
  EXPECT_NEAR(t.roll_rad, 0.0, 1e-12);
}

TEST(Tilt, RollRightLeansTheUpAxisToTheRight) {
  glm::dquat q = glm::angleAxis(30 * kDeg, glm::dvec3(0, 0, 1));
  EXPECT_LT((q * glm::dvec3(0, 1, 0)).x, 0.0);  // x is the character's left
  Tilt t = TiltOf(q);
  EXPECT_NEAR(t.roll_rad, 30 * kDeg, 1e-12);
  EXPECT_NEAR(t.pitch_rad, 0.0, 1e-12);
}

TEST(Tilt, ForwardFallReadsAsPitchWhateverTheHeading) {
  for (double yaw : {0.0, 90.0, -135.0}) {
    glm::dquat q = FromTilt({.pitch_rad = 80 * kDeg, .roll_rad = 0.0, .yaw_rad = yaw * kDeg});
    EXPECT_NEAR(TiltOf(q).pitch_rad, 80 * kDeg, 1e-9) << yaw;
    EXPECT_NEAR(TiltOf(q).roll_rad, 0.0, 1e-9) << yaw;
  }
}

TEST(Tilt, RoundTripsRandomAngles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> a(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> b(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    Tilt in{.pitch_rad = a(rng), .roll_rad = b(rng), .yaw_rad = a(rng)};
    Tilt out = TiltOf(FromTilt(in));
    EXPECT_NEAR(out.pitch_rad, in.pitch_rad, 1e-9);
    EXPECT_NEAR(out.roll_rad, in.roll_rad, 1e-9);
    EXPECT_NEAR(out.yaw_rad, in.yaw_rad, 1e-9);
  }
}

}  // namespace
}  // namespace kobito
