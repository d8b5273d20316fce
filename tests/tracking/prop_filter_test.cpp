// The prop state: smoothing, velocities, held, lost, all on the frame's stamp.
#include "kobito/tracking/prop_filter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "fixture.hpp"

namespace kobito::tracking {
namespace {

constexpr StampNs kFrameNs = 33'333'333;

TEST(PropFilter, VelocitiesOfAMovingTurningCanAndLessJitter) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_edge_m / 2);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise_m(0.0, 0.0005);
  const glm::dvec3 v(0.2, 0.0, -0.1);  // m/s
  const double w = 1.0;                // rad/s about the table's up axis
  double raw_jitter = 0, filtered_jitter = 0;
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
    raw_jitter += glm::length(measured.p.y - truth.p.y);
    filtered_jitter += std::abs(s.T_table_can.p.y - truth.p.y);
  }
  EXPECT_LT(filtered_jitter, 0.7 * raw_jitter);
}

TEST(PropFilter, LiftedAboveTheThresholdIsHeld) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_edge_m / 2);
  const double rest = d.tracking.can_edge_m / 2;
  for (int i = 0; i < 30; ++i) filter.Update(StampNs(i) * kFrameNs, Pose{{0, rest + 0.005, 0}, {}});
  EXPECT_FALSE(filter.state().held);
  for (int i = 30; i < 60; ++i) filter.Update(StampNs(i) * kFrameNs, Pose{{0, rest + 0.05, 0}, {}});
  EXPECT_TRUE(filter.state().held);
  EXPECT_TRUE(filter.state().tracked);
}

TEST(PropFilter, NeverSeenIsNotTracked) {
  DefaultData d = LoadDefaultData();
  PropFilter filter(d.tracking.prop, d.tracking.can_edge_m / 2);
  EXPECT_FALSE(filter.Update(0, std::nullopt).tracked);
  EXPECT_FALSE(filter.Update(kFrameNs, std::nullopt).ever_seen);
}

}  // namespace
}  // namespace kobito::tracking
