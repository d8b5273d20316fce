// The virtual can and the drive's state machine alone (no Bullet): Coulomb friction with
// stiction, the distances a sliding or spinning can coasts, and what makes the drive yield.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "kobito/sim/prop_coupling.hpp"
#include "sim_fixture.hpp"

namespace kobito::sim {
namespace {

// A coupling ticked like World ticks it, with the real can following the virtual can exactly
// follow_lag_s late and a camera frame every tick.
class Bench {
 public:
  Bench()
      : def_(DefaultData::Get().world),
        g_(glm::length(DefaultData::Get().character.gravity_m_s2)),
        coupling_(def_, g_, Rest(), DriveReachOf(def_)) {}

  Pose Rest() const { return {{0.1, def_.can_size_m / 2, -0.05}, {1, 0, 0, 0}}; }
  double g() const { return g_; }
  const WorldDef& def() const { return def_; }
  const DriveView& view() const { return coupling_.view(); }
  PropCoupling& coupling() { return coupling_; }
  double t_s() const { return t_s_; }

  // The real can as an ideal follower reports it now.
  TrackedCan Seen() const {
    const auto lag = std::size_t(std::lround(def_.coupling.follow_lag_s * def_.tick_hz));
    const Pose T = poses_.size() > lag ? poses_[poses_.size() - 1 - lag] : Rest();
    return {.t_s = t_s_, .T_table_can = T, .tracked = true};
  }

  // One tick: the frame (none: the camera is silent), then the physics steps under a constant
  // push (force N and torque N m on the can), then the end of the tick.
  void Tick(std::optional<TrackedCan> frame, glm::dvec2 force_n = {}, double torque_nm = 0.0) {
    if (frame) coupling_.Observe(*frame);
    const double dt = def_.substep_s();
    for (int s = 0; s < def_.substeps; ++s) coupling_.Step(force_n * dt, torque_nm * dt, dt);
    t_s_ += def_.tick_s();
    coupling_.EndTick(t_s_);
    poses_.push_back(view().T_table_can);
  }
  void Ticks(double seconds, glm::dvec2 force_n = {}, double torque_nm = 0.0) {
    for (int i = 0; i < int(std::lround(seconds * def_.tick_hz)); ++i)
      Tick(Seen(), force_n, torque_nm);
  }
  void UntilDriving() {
    Ticks(def_.coupling.resume_s + 2 * def_.tick_s());
    ASSERT_EQ(view().state, DriveState::kDriving);
  }

 private:
  WorldDef def_;
  double g_;
  PropCoupling coupling_;
  double t_s_ = 0.0;
  std::vector<Pose> poses_;
};

double PlaneDistance(const Pose& a, const Pose& b) {
  return std::hypot(a.p.x - b.p.x, a.p.z - b.p.z);
}

double YawDeg(const Pose& T) { return TiltOf(T.q).yaw_rad / kDeg; }

TEST(VirtualCan, StartsYieldedAndDrivesOnceTheTrackedCanHasRested) {
  Bench b;
  EXPECT_EQ(b.view().state, DriveState::kYielded);
  EXPECT_FALSE(b.view().has_target());
  b.UntilDriving();
  EXPECT_EQ(b.view().yields, 0);
}

// Breaking loose takes static_friction m g (0.098 N for the 50 g can), whatever the apparent mass.
TEST(VirtualCan, StictionHoldsItUnderAPushBelowStaticFriction) {
  Bench b;
  b.UntilDriving();
  const double breakaway_n = b.def().coupling.static_friction * b.def().can_mass_kg * b.g();
  b.Ticks(2.0, {0.95 * breakaway_n, 0.0});
  EXPECT_EQ(PlaneDistance(b.view().T_table_can, b.Rest()), 0.0);
  EXPECT_EQ(b.view().v_m_s, glm::dvec2(0.0));
  EXPECT_NEAR(b.view().push_n.x, 0.95 * breakaway_n, 1e-12) << "the push it reports";
  b.Ticks(0.5, {0.0, 1.05 * breakaway_n});
  EXPECT_GT(b.view().T_table_can.p.z - b.Rest().p.z, 0.001);
  EXPECT_EQ(b.view().state, DriveState::kDriving);
}

// Let go at v0, it slides M v0^2 / (2 mu_k m g): the apparent mass M coasts, the real can's
// weight brakes.
TEST(VirtualCan, SlidingCanStopsAfterItsFrictionDistance) {
  Bench b;
  b.UntilDriving();
  const CouplingDef& c = b.def().coupling;
  const double v0 = 0.05, M = c.apparent_mass_kg,
               brake_n = c.sliding_friction * b.def().can_mass_kg * b.g();
  b.coupling().Step({M * v0, 0.0}, 0.0, 0.0);  // an instantaneous shove
  b.Ticks(1.0);
  EXPECT_EQ(b.view().v_m_s, glm::dvec2(0.0)) << "still sliding";
  const double expected_m = M * v0 * v0 / (2 * brake_n);
  EXPECT_NEAR(PlaneDistance(b.view().T_table_can, b.Rest()), expected_m, 0.03 * expected_m);
  EXPECT_NEAR(b.view().T_table_can.p.z, b.Rest().p.z, 1e-12) << "slid sideways";
  testing::Test::RecordProperty("coast_mm", std::to_string(expected_m * 1000));
}

// Spun at w0, it turns I w0^2 / (2 mu_k m g r) with I = M a^2 / 6 and r the mean distance of the
// square base's rim from its centre, a (sqrt 2 + asinh 1) / 4.
TEST(VirtualCan, SpinningCanStopsAfterItsFrictionAngle) {
  Bench b;
  b.UntilDriving();
  const CouplingDef& c = b.def().coupling;
  const double a = b.def().can_size_m, I = c.apparent_mass_kg * a * a / 6;
  const double r = a * (std::numbers::sqrt2 + std::asinh(1.0)) / 4;
  const double w0 = 2.0, torque_nm = c.sliding_friction * b.def().can_mass_kg * b.g() * r;
  b.coupling().Step({0.0, 0.0}, I * w0, 0.0);
  b.Ticks(1.0);
  EXPECT_EQ(b.view().yaw_rate_rad_s, 0.0) << "still spinning";
  const double expected_deg = I * w0 * w0 / (2 * torque_nm) / kDeg;
  EXPECT_NEAR(YawDeg(b.view().T_table_can), expected_deg, 0.03 * expected_deg);
  EXPECT_LT(PlaneDistance(b.view().T_table_can, b.Rest()), 1e-12) << "a pure spin moved it";
}

TEST(VirtualCan, TippedCanYieldsButACanOnAnotherFaceIsLevel) {
  Bench b;
  b.UntilDriving();
  TrackedCan tipped = b.Seen();
  tipped.T_table_can.q = glm::angleAxis(10 * kDeg, glm::dvec3(1, 0, 0));
  b.Tick(tipped);
  EXPECT_EQ(b.view().state, DriveState::kYielded);
  EXPECT_EQ(b.view().yields, 1);
  // Put down on a side face, turned 30 degrees: level again, and the target keeps that face up.
  TrackedCan side = b.Seen();
  side.T_table_can.q = glm::angleAxis(30 * kDeg, glm::dvec3(0, 1, 0)) *
                       glm::angleAxis(std::numbers::pi / 2, glm::dvec3(0, 0, 1));
  for (int i = 0; i < 2 * b.def().tick_hz; ++i) {
    side.t_s = b.t_s();
    b.Tick(side);
  }
  EXPECT_EQ(b.view().state, DriveState::kDriving);
  const glm::dquat q = b.view().T_table_can.q;
  EXPECT_NEAR(glm::dot(q * glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0)), 1.0, 1e-9);
}

TEST(VirtualCan, SilentCameraYieldsAfterStaleTime) {
  Bench b;
  b.UntilDriving();
  // UntilDriving's last frame came at the start of its last tick.
  const double last_frame_s = b.t_s() - b.def().tick_s(), stale_s = b.def().coupling.stale_s;
  while (b.t_s() + b.def().tick_s() - last_frame_s <= stale_s + 1e-9) b.Tick(std::nullopt);
  EXPECT_EQ(b.view().state, DriveState::kDriving) << "yielded before stale_s";
  b.Tick(std::nullopt);
  EXPECT_EQ(b.view().state, DriveState::kYielded);
}

TEST(VirtualCan, FrameOlderThanTheLastIsRejected) {
  Bench b;
  b.UntilDriving();
  TrackedCan old = b.Seen();
  old.t_s -= 1.0;
  old.T_table_can.p.x += 0.1;  // would be a departure
  b.Tick(old);
  EXPECT_EQ(b.view().rejected, 1);
  EXPECT_EQ(b.view().state, DriveState::kDriving);
}

TEST(VirtualCan, NonFiniteImpulseIsIgnoredAndABlowUpYields) {
  Bench b;
  b.UntilDriving();
  b.coupling().Step({std::nan(""), 0.0}, 0.0, b.def().substep_s());
  EXPECT_EQ(b.view().rejected, 1);
  EXPECT_EQ(b.view().state, DriveState::kDriving);
  EXPECT_EQ(PlaneDistance(b.view().T_table_can, b.Rest()), 0.0);
  // An impulse that would fling it faster than the world's speed limit: a blow-up, not a push.
  b.coupling().Step({b.def().coupling.apparent_mass_kg * 2 * b.def().max_speed_m_s, 0.0}, 0.0,
                    b.def().substep_s());
  EXPECT_EQ(b.view().rejected, 2);
  EXPECT_EQ(b.view().state, DriveState::kYielded);
  EXPECT_EQ(PlaneDistance(b.view().T_table_can, b.Rest()), 0.0);
}

}  // namespace
}  // namespace kobito::sim
