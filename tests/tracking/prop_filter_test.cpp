// The prop state: smoothing, velocities, held, lost, all on the frame's stamp.
#include "kobito/tracking/prop_filter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "fixture.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::tracking {
namespace {

constexpr StampNs kFrameNs = 33'333'333;

// At the measurement noise the filter is set for, a can moving and turning at constant speed:
// the state is where the can is at each frame's exposure (no lag), with its velocities.
TEST(PropFilter, AMovingTurningCanIsWhereItIsNowWithItsVelocities) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_size_m / 2);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise_m(0.0, d.tracking.prop.position_noise_m);
  const glm::dvec3 v(0.2, 0.0, -0.1);  // m/s
  const double w = 1.0;                // rad/s about the table's up axis
  for (int i = 0; i < 90; ++i) {
    const double t = i / 30.0;
    const Pose truth{glm::dvec3(0, 0.04, 0) + v * t, glm::angleAxis(w * t, glm::dvec3(0, 1, 0))};
    Pose measured = truth;
    measured.p += glm::dvec3(noise_m(rng), noise_m(rng), noise_m(rng));
    const PropState& s = filter.Update(StampNs(i) * kFrameNs, measured);
    EXPECT_EQ(s.stamp_ns, StampNs(i) * kFrameNs);
    if (i < 30) continue;  // settled after a second
    EXPECT_NEAR(s.v_m_s.x, v.x, 0.03) << "frame " << i;
    EXPECT_NEAR(s.v_m_s.z, v.z, 0.03) << "frame " << i;
    EXPECT_NEAR(s.w_rad_s.y, w, 0.1) << "frame " << i;
    EXPECT_FALSE(s.held);
    EXPECT_LT(glm::length(s.T_table_can.p - truth.p), 0.0005) << "frame " << i;
    EXPECT_LT(AngleBetween(s.T_table_can.q, truth.q), glm::radians(0.1)) << "frame " << i;
  }
}

// A can standing still: the state jitters less than the measurements (the rendered scene's
// figures are in accuracy_test).
TEST(PropFilter, AtRestTheStateIsSteadierThanTheMeasurements) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_size_m / 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise_m(0.0, d.tracking.prop.position_noise_m);
  const Pose truth{glm::dvec3(0.1, d.tracking.can_size_m / 2, -0.05), {}};
  double raw_m2 = 0, state_m2 = 0;
  for (int i = 0; i < 150; ++i) {
    Pose measured = truth;
    measured.p += glm::dvec3(noise_m(rng), noise_m(rng), noise_m(rng));
    const PropState& s = filter.Update(StampNs(i) * kFrameNs, measured);
    if (i < 30) continue;
    raw_m2 += glm::dot(measured.p - truth.p, measured.p - truth.p);
    state_m2 += glm::dot(s.T_table_can.p - truth.p, s.T_table_can.p - truth.p);
  }
  std::printf("at rest: state %.1f%% of the measurements' RMS jitter\n",
              100 * std::sqrt(state_m2 / raw_m2));
  EXPECT_LT(state_m2, 0.75 * 0.75 * raw_m2);
}

TEST(PropFilter, LiftedAboveTheThresholdIsHeld) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_size_m / 2);
  const double rest = d.tracking.can_size_m / 2;
  for (int i = 0; i < 30; ++i) filter.Update(StampNs(i) * kFrameNs, Pose{{0, rest + 0.005, 0}, {}});
  EXPECT_FALSE(filter.state().held);
  for (int i = 30; i < 60; ++i) filter.Update(StampNs(i) * kFrameNs, Pose{{0, rest + 0.05, 0}, {}});
  EXPECT_TRUE(filter.state().held);
  EXPECT_TRUE(filter.state().tracked);
}

TEST(PropFilter, NeverSeenIsNotTracked) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_size_m / 2);
  EXPECT_FALSE(filter.Update(0, std::nullopt).tracked);
  EXPECT_FALSE(filter.Update(kFrameNs, std::nullopt).ever_seen);
}

}  // namespace
}  // namespace kobito::tracking
