// The prop drive's coupling (docs/prop-coupling.md) in the Bullet world with a Kobito, closed
// through an ideal actuator and camera: the can a Kobito pushes, and the drive yielding to a
// visitor who holds or lifts it and to a broken tracker.
#include "kobito/sim/prop_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "kobito/sim/world.hpp"
#include "sim_fixture.hpp"

namespace kobito::sim {
namespace {

double PlaneDistance(const glm::dvec3& a, const glm::dvec3& b) {
  return std::hypot(a.x - b.x, a.z - b.z);
}

bool Finite(const DriveView& v) {
  const Pose& T = v.T_table_can;
  return std::isfinite(T.p.x + T.p.y + T.p.z + T.q.w + T.q.x + T.q.y + T.q.z + v.v_m_s.x +
                       v.v_m_s.y + v.yaw_rate_rad_s);
}

// The push scenario's Kobito and can, the can tracked (kinematic) and driven.
World DrivenPush() {
  const DefaultData& d = DefaultData::Get();
  auto w = World::Create(d.world, d.character);
  EXPECT_TRUE(w) << w.error().message();
  auto scenario = d.scenarios.Find("push");
  EXPECT_TRUE(scenario);
  const KobitoSpawnDef& k = (*scenario)->kobitos.at(0);
  w->AddKobito({k.p_m, FromTilt({.yaw_rad = k.yaw_deg * kDeg})}, k.behaviour);
  w->AddCan({(*scenario)->cans.at(0).p_m, {1, 0, 0, 0}}, CanMode::kKinematic);
  w->EnableDrive(0, DriveReachOf(d.world));
  return std::move(*w);
}

// The real can under an ideal actuator and camera: it is where the drive's target was two camera
// frames (30 Hz) earlier, unless a visitor holds or lifts it. Every other tick (60 Hz) a camera
// frame is observed and becomes the kinematic can's target over the ticks up to the next frame,
// as the runtime's pipeline does.
class IdealFollower {
 public:
  static constexpr int kTicksPerFrame = 2;
  static constexpr int kLagTicks = 2 * kTicksPerFrame;

  explicit IdealFollower(World& world)
      : world_(world), real_(world.can(0).T_table_can), seen_(real_), from_(real_) {}

  // A visitor holds the real can where it is, or lets go.
  void Hold(bool held) { held_ = held; }
  // A visitor lifts the real can by this much (0: puts it down).
  void Lift(double lift_m) { lift_m_ = lift_m; }
  // A broken tracker: the next frames report this instead of the real can (nullopt: repaired).
  void Corrupt(std::optional<TrackedCan> frame) { corrupt_ = frame; }

  void Tick() {
    const int phase = int(world_.tick() % kTicksPerFrame);
    if (phase == 0) Frame();
    world_.SetCanTarget(0, Interpolated(phase + 1));
    world_.Tick();
    targets_.push_back(world_.drive(0));
  }

  // Ticks until the Kobito has pushed the moving can for a second; false if not by limit_s.
  bool UntilPushing(double limit_s = 10.0) {
    int pushing = 0;
    while (world_.time_s() < limit_s && pushing < world_.def().tick_hz) {
      Tick();
      const bool now =
          world_.kobito(0).ai.action == Action::kPush && glm::length(world_.drive(0).v_m_s) > 0.02;
      pushing = now ? pushing + 1 : 0;
    }
    return pushing >= world_.def().tick_hz;
  }

  const Pose& real() const { return real_; }
  const std::vector<DriveView>& targets() const { return targets_; }

 private:
  void Frame() {
    const Pose before = real_;
    const auto n = targets_.size();
    if (!held_ && n >= kLagTicks && targets_[n - kLagTicks].has_target())
      real_ = targets_[n - kLagTicks].T_table_can;
    real_.p.y = world_.def().can_size_m / 2 + lift_m_;
    const double dt_s = kTicksPerFrame * world_.def().tick_s();
    TrackedCan seen{.t_s = world_.time_s(),
                    .T_table_can = real_,
                    .v_m_s = (real_.p - before.p) / dt_s,
                    .tracked = true,
                    .held = lift_m_ > 0.015};  // the tracker's held_above_m
    if (corrupt_) {
      seen = *corrupt_;
      seen.t_s = world_.time_s();
    }
    world_.ObserveCan(0, seen);
    from_ = seen_;
    seen_ = real_;
  }

  Pose Interpolated(int k) const {
    const double f = double(k) / kTicksPerFrame;
    return {glm::mix(from_.p, seen_.p, f), glm::slerp(from_.q, seen_.q, f)};
  }

  World& world_;
  Pose real_, seen_, from_;
  bool held_ = false;
  double lift_m_ = 0.0;
  std::optional<TrackedCan> corrupt_;
  std::vector<DriveView> targets_;
};

// What the can did over a run.
struct Travel {
  double distance_m = 0, heading_deg = 0, peak_speed_m_s = 0;
  int push_ticks = 0;

  void Add(const glm::dvec3& p, double speed_m_s, bool pushing) {
    path.push_back(p);
    peak_speed_m_s = std::max(peak_speed_m_s, speed_m_s);
    push_ticks += pushing;
    const glm::dvec3 d = path.back() - path.front();
    distance_m = std::hypot(d.x, d.z);
    heading_deg = std::atan2(d.z, d.x) / kDeg;
  }
  std::vector<glm::dvec3> path;
};

// The reference is the dynamic-can push scenario: the same Kobito pushing a Bullet can of the
// real can's mass and friction, with no loop around it.
TEST(PropCoupling, KobitoPushesTheDrivenCanLikeTheDynamicCan) {
  const DefaultData& d = DefaultData::Get();
  const double seconds = 40.0;  // pushing at 5 cm/s on the paper's time scale
  Travel dynamic;
  for (const Sample& s : RunScenario("push", seconds))
    dynamic.Add(s.can.T_table_can.p, std::hypot(s.can.v_m_s.x, s.can.v_m_s.z),
                s.kobito.ai.action == Action::kPush);

  World w = DrivenPush();
  IdealFollower loop(w);
  Travel driven;
  // It ends at the drive's workspace edge (x = 0.54 m or z = 0.34 m), which stops the virtual can
  // as a wall: `over_m` is how far past the nearer edge it got (negative: inside).
  const glm::dvec2 reach_m = DriveReachOf(d.world).max_xz_m;
  double max_departure_m = 0.0, max_over_m = -1.0;
  for (int i = 0; i < int(seconds * d.world.tick_hz); ++i) {
    loop.Tick();
    ASSERT_EQ(w.kobito(0).ai.posture, Posture::kNormal) << "fell at t = " << w.time_s();
    driven.Add(loop.real().p, glm::length(w.drive(0).v_m_s),
               w.kobito(0).ai.action == Action::kPush);
    max_departure_m = std::max(max_departure_m, w.drive(0).departure_m);
    const glm::dvec3& p = w.drive(0).T_table_can.p;
    max_over_m =
        std::max(max_over_m, std::max(std::abs(p.x) - reach_m.x, std::abs(p.z) - reach_m.y));
  }
  EXPECT_EQ(w.drive(0).yields, 0) << "an ideal follower never departs from the target";
  EXPECT_LE(max_over_m, 1e-9) << "pushed past the drive's workspace";
  EXPECT_GT(max_over_m, -0.001) << "never reached the workspace's edge";
  EXPECT_NEAR(driven.distance_m, dynamic.distance_m, 0.3 * dynamic.distance_m);
  // The virtual can turns further under the Kobito's off-centre push than Bullet's box, which
  // tips onto its leading edge, and heads off a little wider with it (15 against 1 degree).
  EXPECT_NEAR(driven.heading_deg, dynamic.heading_deg, 20.0);
  EXPECT_GT(driven.push_ticks, 0.7 * dynamic.push_ticks) << "the Kobito stopped pushing";
  // The loop's delay must not make the can lurch ahead of the Kobito and stop again.
  EXPECT_LT(driven.peak_speed_m_s, 1.5 * dynamic.peak_speed_m_s);
  testing::Test::RecordProperty("max_departure_um", int(max_departure_m * 1e6));
  for (const auto& [name, t] : {std::pair{"dynamic", &dynamic}, std::pair{"driven", &driven}}) {
    const std::string n = name;
    testing::Test::RecordProperty(n + "_travel_mm", int(t->distance_m * 1000));
    testing::Test::RecordProperty(n + "_heading_deg", int(std::lround(t->heading_deg)));
    testing::Test::RecordProperty(n + "_peak_mm_s", int(t->peak_speed_m_s * 1000));
    testing::Test::RecordProperty(n + "_push_ticks", t->push_ticks);
  }
}

// Nobody touches the can: in the closed loop (driving, not yielded) the virtual can asks the
// actuator for no motion at all. Stiction under a real push is prop_coupling_unit_test's.
TEST(PropCoupling, VirtualCanStaysPutWhenNobodyPushes) {
  const DefaultData& d = DefaultData::Get();
  auto created = World::Create(d.world, d.character);
  ASSERT_TRUE(created);
  World& w = *created;
  w.AddCan({{0.0, d.world.can_size_m / 2, 0.0}, {1, 0, 0, 0}}, CanMode::kKinematic);
  w.AddKobito({{0.0, 0.0, -0.1}, {1, 0, 0, 0}}, Behaviour::kStand);
  w.EnableDrive(0, DriveReachOf(d.world));
  IdealFollower loop(w);
  const glm::dvec3 start = w.can(0).T_table_can.p;
  double worst_m = 0.0;
  for (int i = 0; i < 10 * d.world.tick_hz; ++i) {
    loop.Tick();
    worst_m = std::max(worst_m, PlaneDistance(w.drive(0).T_table_can.p, start));
  }
  EXPECT_EQ(w.drive(0).state, DriveState::kDriving);
  EXPECT_EQ(w.drive(0).yields, 0);
  EXPECT_LT(worst_m, 0.0005);
}

// A visitor grabs the can while the Kobito pushes it and holds it still for 0.9 s (less than
// the rest it takes to drive again): the drive yields within 200 ms and commands nothing more
// until the hand lets go; then the can rests, the drive takes over again and the Kobito moves it.
TEST(PropCoupling, VisitorHoldingTheCanMakesTheDriveYieldWithin200ms) {
  const DefaultData& d = DefaultData::Get();
  World w = DrivenPush();
  IdealFollower loop(w);
  ASSERT_TRUE(loop.UntilPushing()) << "the Kobito never pushed the can";
  const std::int64_t hold_tick = w.tick();
  loop.Hold(true);
  std::optional<double> yielded_after_s;
  for (int i = 0; i < int(0.9 * d.world.tick_hz); ++i) {
    loop.Tick();
    const bool driving = w.drive(0).has_target();
    if (!yielded_after_s && !driving)
      yielded_after_s = double(w.tick() - hold_tick) * d.world.tick_s();
    if (yielded_after_s) {
      ASSERT_FALSE(driving) << "a target while held, t = " << w.time_s();
    }
  }
  ASSERT_TRUE(yielded_after_s) << "the drive never yielded to the hand";
  EXPECT_LE(*yielded_after_s, 0.2);
  EXPECT_EQ(w.drive(0).yields, 1);
  testing::Test::RecordProperty("yield_after_ms", int(std::lround(*yielded_after_s * 1000)));

  loop.Hold(false);
  const glm::dvec3 released_at = loop.real().p;
  for (int i = 0; i < 3 * d.world.tick_hz; ++i) loop.Tick();
  EXPECT_EQ(w.drive(0).state, DriveState::kDriving);
  EXPECT_GT(PlaneDistance(loop.real().p, released_at), 0.01) << "the Kobito no longer moves it";
}

// Held for 5 s, the can is probed once per resume_s (nothing else tells a hand from a can at
// rest): a probe from standstill drives until the virtual can, accelerating at (F_push - mu m g)
// / apparent mass, is depart_m ahead of where the real can should be, about follow_lag_s +
// sqrt(2 depart_m M / 8.3 mN) + depart_s = 0.36 s on the paper's time scale (the push's 12 mN
// against 3.7 mN of friction, M = 0.05 kg), and pulls the target under 2.5 cm.
TEST(PropCoupling, LongHoldIsProbedBriefly) {
  const DefaultData& d = DefaultData::Get();
  World w = DrivenPush();
  IdealFollower loop(w);
  ASSERT_TRUE(loop.UntilPushing());
  loop.Hold(true);
  const glm::dvec3 held_at = loop.real().p;
  int driving_ticks = 0, longest = 0, run = 0;
  double farthest_m = 0.0;
  for (int i = 0; i < 5 * d.world.tick_hz; ++i) {
    loop.Tick();
    run = w.drive(0).has_target() ? run + 1 : 0;
    driving_ticks += run > 0;
    longest = std::max(longest, run);
    if (run > 0)
      farthest_m = std::max(farthest_m, PlaneDistance(w.drive(0).T_table_can.p, held_at));
  }
  EXPECT_GE(w.drive(0).yields, 4) << "probed once a second";
  EXPECT_LE(longest * d.world.tick_s(), 0.5);
  EXPECT_LT(farthest_m, 0.025);
  testing::Test::RecordProperty("probe_ms", int(longest * 1000 / d.world.tick_hz));
  testing::Test::RecordProperty("probe_pull_mm", int(farthest_m * 1000));
  testing::Test::RecordProperty("driving_ms_while_held", driving_ticks * 1000 / d.world.tick_hz);
}

// Lifted 6 mm (under the tracker's own 15 mm "held"), the can yields at the first frame that
// shows it, stays yielded while up and is driven again once it has rested on the table.
TEST(PropCoupling, LiftedCanYieldsAtTheFirstFrame) {
  const DefaultData& d = DefaultData::Get();
  World w = DrivenPush();
  IdealFollower loop(w);
  ASSERT_TRUE(loop.UntilPushing());
  ASSERT_EQ(w.tick() % IdealFollower::kTicksPerFrame, 0) << "the next tick takes a frame";
  loop.Lift(0.006);
  loop.Tick();
  EXPECT_EQ(w.drive(0).state, DriveState::kYielded);
  for (int i = 0; i < d.world.tick_hz; ++i) {
    loop.Tick();
    ASSERT_FALSE(w.drive(0).has_target()) << "t = " << w.time_s();
  }
  loop.Lift(0.0);
  for (int i = 0; i < 2 * d.world.tick_hz; ++i) loop.Tick();
  EXPECT_EQ(w.drive(0).state, DriveState::kDriving);
}

// A tracker gone wrong (NaN or absurd poses, infinite velocity, a lost can) while the Kobito
// pushes: the drive yields, every target it reports stays finite and on the table, and it takes
// over again once the tracker is sane.
TEST(PropCoupling, BrokenTrackingNeverMakesANaNTarget) {
  const DefaultData& d = DefaultData::Get();
  const double nan = std::nan(""), inf = INFINITY;
  const Pose rest{{0.1, d.world.can_size_m / 2, 0.05}, {1, 0, 0, 0}};
  const TrackedCan broken[] = {
      {.T_table_can = {{nan, 0.04, 0.0}, {1, 0, 0, 0}}, .tracked = true},
      {.T_table_can = {rest.p, {nan, 0, 0, 0}}, .tracked = true},
      {.T_table_can = {{1e30, 0.04, -1e30}, {1, 0, 0, 0}}, .tracked = true},
      {.T_table_can = rest, .v_m_s = {inf, 0, 0}, .tracked = true},
      {.T_table_can = rest, .tracked = false},
  };
  for (const TrackedCan& frame : broken) {
    World w = DrivenPush();
    IdealFollower loop(w);
    ASSERT_TRUE(loop.UntilPushing());
    loop.Corrupt(frame);
    for (int i = 0; i < d.world.tick_hz / 2; ++i) {
      loop.Tick();
      ASSERT_TRUE(Finite(w.drive(0))) << "t = " << w.time_s();
      ASSERT_LT(std::abs(w.drive(0).T_table_can.p.x), d.world.table_size_m.x / 2);
    }
    EXPECT_EQ(w.drive(0).state, DriveState::kYielded);
    loop.Corrupt(std::nullopt);
    for (int i = 0; i < 3 * d.world.tick_hz; ++i) {
      loop.Tick();
      ASSERT_TRUE(Finite(w.drive(0)));
    }
    EXPECT_EQ(w.drive(0).state, DriveState::kDriving) << "never took over again";
  }
}

}  // namespace
}  // namespace kobito::sim
