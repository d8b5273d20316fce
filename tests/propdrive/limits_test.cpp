// Host-side safety (docs/prop-drive.md, "Safety"): whatever the simulation asks for, a setpoint
// never leaves the workspace and never moves or accelerates faster than the limits.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <random>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"

namespace kobito::propdrive {
namespace {

struct Defaults {
  WorldDef world;
  PropDriveDef config;
  Workspace workspace;
  SafetyLimits limits;
};

const Defaults& Default() {
  static const Defaults d = [] {
    Defaults out;
    auto world = LoadWorldDef(DefaultDataDir() / "world.toml");
    auto config = LoadPropDriveDef(DefaultDataDir() / "prop_drive.toml");
    EXPECT_TRUE(world && config);
    out.world = *world;
    out.config = *config;
    out.workspace = *WorkspaceFromTable(world->table_size_m, config->drive.margin_m);
    out.limits = MakeSafetyLimits(config->drive, out.workspace);
    return out;
  }();
  return d;
}

TEST(PropLimits, WorkspaceIsTheTableTopMinusTheMargin) {
  const Workspace& w = Default().workspace;
  // world.toml: 1.2 x 0.8 m table; prop_drive.toml: 6 cm margin.
  EXPECT_NEAR(w.min_xz_m.x, -0.54, 1e-12);
  EXPECT_NEAR(w.max_xz_m.x, 0.54, 1e-12);
  EXPECT_NEAR(w.min_xz_m.y, -0.34, 1e-12);
  EXPECT_NEAR(w.max_xz_m.y, 0.34, 1e-12);
  auto none = WorkspaceFromTable({1.2, 0.03, 0.8}, 0.4);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find("margin of 0.4 m"), std::string::npos);
}

TEST(PropLimits, StageTransformMapsBothWays) {
  const StageTransform T = StageTransform::Similarity(0.3, 1.02, {0.01, -0.02}, true);
  ASSERT_TRUE(T.Check());
  const glm::dvec2 p{0.2, -0.1};
  EXPECT_NEAR(glm::length(T.ToTable(T.ToStage(p)) - p), 0.0, 1e-12);
  EXPECT_NEAR(T.Stretch(), 1.02, 1e-12);
  EXPECT_NEAR(glm::length(T.VelocityToTable({0.1, 0.0})), 0.102, 1e-12);
  StageTransform flat;
  flat.A = glm::dmat2(1.0, 0.0, 0.0, 0.0);
  EXPECT_FALSE(flat.Check());
}

// Draws the nasty targets a broken simulation might produce.
double Nasty(std::mt19937_64& rng, double typical) {
  switch (rng() % 10) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return (rng() & 1 ? 1 : -1) * std::numeric_limits<double>::infinity();
    case 2:
      return (rng() & 1 ? 1 : -1) * 1e300;
    case 3:
      return std::ldexp(double(rng() % 1000) - 500, int(rng() % 40));  // huge but finite
    default:
      return (double(rng() % 2000001) / 1e6 - 1.0) * typical;
  }
}

TEST(PropLimits, HundredThousandRandomTargetsStayInsideTheLimits) {
  const SafetyLimits& lim = Default().limits;
  // The setpoint goes to the stage through a calibration that is not the identity; the command
  // on the wire is in whole micrometres.
  const StageTransform T = StageTransform::Similarity(0.4, 0.98, {0.003, -0.004}, true);
  SafetyLimiter limiter(lim);
  std::mt19937_64 rng(20240611);
  const double tol = 1e-9;
  glm::dvec2 v_prev = limiter.last().v_xz_m_s, p_prev = limiter.last().p_xz_m;
  int stopped = 0, moved = 0;
  for (int i = 0; i < 100000; ++i) {
    std::optional<CanTarget> target;
    if (rng() % 50 != 0) {
      target = CanTarget{.p_xz_m = {Nasty(rng, 1.0), Nasty(rng, 0.6)},
                         .speed_limit_m_s = rng() % 4 == 0 ? Nasty(rng, 1.0) : 0.3,
                         .magnet = rng() % 2 == 0,
                         .tracking_age_s = rng() % 5 == 0 ? Nasty(rng, 0.5) : 0.01};
    }
    // The driver's period with jitter, sometimes a stall, a repeat or nonsense.
    double dt = 0.01 * (0.5 + double(rng() % 1000) / 1000);
    if (rng() % 100 == 0) dt = Nasty(rng, 1.0);
    const LimitedCommand c = limiter.Step(target, dt);
    const double h = std::isfinite(dt) ? std::clamp(dt, 0.0, 0.1) : 0.0;

    ASSERT_TRUE(lim.workspace.Contains(c.p_xz_m)) << i << ": " << c.p_xz_m.x << ", " << c.p_xz_m.y;
    // The device runs on with the setpoint's velocity for up to kExtrapolateMs: inside too.
    ASSERT_TRUE(lim.workspace.Contains(c.p_xz_m + c.v_xz_m_s * (wire::kExtrapolateMs * 1e-3))) << i;
    ASSERT_LE(glm::length(c.v_xz_m_s), lim.speed_m_s * (1 + tol)) << i;
    ASSERT_LE(glm::length(c.v_xz_m_s - v_prev), lim.accel_m_s2 * h * (1 + tol) + 1e-15) << i;
    ASSERT_LE(glm::length(c.p_xz_m - p_prev), lim.speed_m_s * h * (1 + tol) + 1e-15) << i;
    // Through the stage frame in whole micrometres and back: still inside, within 1 µm.
    const glm::dvec2 s = T.ToStage(c.p_xz_m);
    const glm::dvec2 back = T.ToTable({std::round(s.x * 1e6) * 1e-6, std::round(s.y * 1e6) * 1e-6});
    const Workspace within_1um{lim.workspace.min_xz_m - 1e-6, lim.workspace.max_xz_m + 1e-6};
    ASSERT_TRUE(within_1um.Contains(back)) << i;
    if (!target || (c.flags & (kLimitInvalid | kLimitStale))) {
      ASSERT_FALSE(c.magnet) << i;
      ++stopped;
    }
    if (glm::length(c.p_xz_m - p_prev) > 0) ++moved;
    v_prev = c.v_xz_m_s;
    p_prev = c.p_xz_m;
  }
  // The draw exercised both sides: plenty of motion and plenty of refusals.
  EXPECT_GT(moved, 30000);
  EXPECT_GT(stopped, 10000);
}

TEST(PropLimits, ReachesATargetAndStopsOnIt) {
  const SafetyLimits& lim = Default().limits;
  SafetyLimiter limiter(lim);
  limiter.Reset({-0.3, 0.0});
  const CanTarget target{.p_xz_m = {0.3, 0.1}};
  double t = 0, top_speed = 0;
  while (t < 5.0 && glm::length(limiter.last().p_xz_m - target.p_xz_m) > 0) {
    top_speed = std::max(top_speed, glm::length(limiter.Step(target, 0.01).v_xz_m_s));
    t += 0.01;
  }
  EXPECT_EQ(limiter.last().p_xz_m, target.p_xz_m);
  // It lands with the last step's speed and is at rest one step later, still on the target.
  limiter.Step(target, 0.01);
  EXPECT_EQ(limiter.last().p_xz_m, target.p_xz_m);
  EXPECT_EQ(glm::length(limiter.last().v_xz_m_s), 0.0);
  EXPECT_NEAR(top_speed, lim.speed_m_s, 1e-9);
  // 0.608 m at 0.3 m/s, plus speeding up and braking (the limiter brakes at a / sqrt(2)).
  EXPECT_GT(t, 0.608 / lim.speed_m_s);
  EXPECT_LT(t, 0.608 / lim.speed_m_s + 1.5 * lim.speed_m_s / lim.accel_m_s2 * std::sqrt(2.0));
}

TEST(PropLimits, TargetBeyondTheEdgeStopsAtTheMargin) {
  const SafetyLimits& lim = Default().limits;
  SafetyLimiter limiter(lim);
  LimitedCommand c;
  for (int i = 0; i < 500; ++i) c = limiter.Step(CanTarget{.p_xz_m = {5.0, -0.2}}, 0.01);
  EXPECT_EQ(c.p_xz_m, glm::dvec2(limiter.reach().max_xz_m.x, -0.2));
  EXPECT_TRUE(c.flags & kLimitClamped);
  // Short of the workspace's edge (0.54 m) by the sliver the device's extrapolation needs.
  EXPECT_NEAR(c.p_xz_m.x, 0.54 - 1.5 / std::sqrt(2.0) * 0.05 * 0.05 / 2, 1e-12);
}

TEST(PropLimits, StaleTrackingBrakesAndReleasesTheMagnet) {
  const SafetyLimits& lim = Default().limits;
  SafetyLimiter limiter(lim);
  for (int i = 0; i < 100; ++i) limiter.Step(CanTarget{.p_xz_m = {0.5, 0.0}}, 0.01);
  ASSERT_NEAR(glm::length(limiter.last().v_xz_m_s), lim.speed_m_s, 1e-9);
  const double braking_s = lim.speed_m_s / lim.accel_m_s2;
  LimitedCommand c;
  for (int i = 0; i * 0.01 < braking_s + 0.011; ++i)
    c = limiter.Step(CanTarget{.p_xz_m = {0.5, 0.0}, .tracking_age_s = 0.3}, 0.01);
  EXPECT_EQ(glm::length(c.v_xz_m_s), 0.0);
  EXPECT_FALSE(c.magnet);
  EXPECT_TRUE(c.flags & kLimitStale);
}

}  // namespace
}  // namespace kobito::propdrive
