// The acceptance scenarios of the Kobito simulation (issue: foundation and the Kobito simulation),
// asserted as a visitor would see them: metres moved, degrees tilted, seconds to get up.
#include <algorithm>
#include <cmath>

#include "sim_fixture.hpp"

namespace kobito::sim {
namespace {

double PlaneDistance(const glm::dvec3& a, const glm::dvec3& b) {
  return std::hypot(a.x - b.x, a.z - b.z);
}

// Heading error between the Kobito's forward axis and the direction to the can, degrees.
double HeadingErrorDeg(const Sample& s) {
  const glm::dvec3 to = s.can.T_table_can.p - s.kobito.T_table_body.p;
  double e = std::atan2(to.x, to.z) / kDeg - s.yaw_deg;
  return std::abs(std::remainder(e, 360.0));
}

TEST(Scenario, PushReachesTheCanFacingItAndMovesIt10cmWithoutFalling) {
  auto run = RunScenario("push", 20.0);
  const glm::dvec3 can_start = run.front().can.T_table_can.p;
  auto first_push = std::ranges::find_if(
      run, [](const Sample& s) { return s.kobito.ai.action == Action::kPush; });
  ASSERT_NE(first_push, run.end()) << "the Kobito never pushed";
  EXPECT_LT(HeadingErrorDeg(*first_push), 15.0) << "pushing at t = " << first_push->t_s;
  const double moved = PlaneDistance(run.back().can.T_table_can.p, can_start);
  EXPECT_GT(moved, 0.10) << "the can moved " << moved << " m";
  for (const Sample& s : run)
    ASSERT_EQ(s.kobito.ai.posture, Posture::kNormal) << "fell at t = " << s.t_s;
  testing::Test::RecordProperty("can_moved_mm", int(moved * 1000));
  testing::Test::RecordProperty("first_push_s", std::to_string(first_push->t_s));
}

// A poke knocks the Kobito over the expected way, and it gets up again through
// settle -> standup -> normal within 15 s, the stand-up (to pitch and roll under 10 degrees)
// taking at least min_standup_s.
void ExpectPokeFallAndRecovery(const std::string& name, auto tipped, double min_standup_s) {
  auto run = RunScenario(name, 15.0);
  auto fall = std::ranges::find_if(run, tipped);
  ASSERT_NE(fall, run.end()) << name << ": never tipped over the expected way";
  auto settle = std::find_if(
      fall, run.end(), [](const Sample& s) { return s.kobito.ai.posture == Posture::kSettle; });
  if (settle == run.end())  // the fall may have started settle before the tilt peaked
    settle = std::find_if(run.begin(), fall,
                          [](const Sample& s) { return s.kobito.ai.posture == Posture::kSettle; });
  ASSERT_NE(settle, run.end()) << name << ": never settled";
  auto standup = std::find_if(
      settle, run.end(), [](const Sample& s) { return s.kobito.ai.posture == Posture::kStandup; });
  ASSERT_NE(standup, run.end()) << name << ": never stood up";
  auto normal = std::find_if(
      standup, run.end(), [](const Sample& s) { return s.kobito.ai.posture == Posture::kNormal; });
  ASSERT_NE(normal, run.end()) << name << ": stand-up never finished";
  auto upright = std::find_if(standup, run.end(), [](const Sample& s) {
    return std::abs(s.pitch_deg) < 10.0 && std::abs(s.roll_deg) < 10.0;
  });
  ASSERT_NE(upright, run.end());
  EXPECT_GE(upright->t_s - standup->t_s, min_standup_s - 1e-9) << name;
  const Sample& end = run.back();
  EXPECT_EQ(end.resets, 0) << name << ": the Kobito was reset";
  EXPECT_EQ(end.kobito.ai.posture, Posture::kNormal);
  EXPECT_LT(std::abs(end.pitch_deg), 10.0);
  EXPECT_LT(std::abs(end.roll_deg), 10.0);
  testing::Test::RecordProperty("upright_again_s", std::to_string(normal->t_s));
  testing::Test::RecordProperty("standup_s", std::to_string(upright->t_s - standup->t_s));
}

// Gravity alone: a limp Kobito released at rest from a 20 degree tilt lies down (|pitch| > 60)
// no sooner than 0.4 s later (about 0.6 s on the paper's time scale, 0.13 s with real gravity).
void ExpectSlowTip(const std::string& name, double sign) {
  auto run = RunScenario(name, 5.0);
  auto lying =
      std::ranges::find_if(run, [](const Sample& s) { return std::abs(s.pitch_deg) > 60.0; });
  ASSERT_NE(lying, run.end()) << name << ": never lay down";
  EXPECT_GT(sign * lying->pitch_deg, 0.0) << name << ": fell the wrong way";
  EXPECT_GE(lying->t_s, 0.4) << name;
  testing::Test::RecordProperty("lying_after_s", std::to_string(lying->t_s));
}

TEST(Scenario, TippedForwardItTakesOverHalfASecondToLieDown) { ExpectSlowTip("tip-forward", 1.0); }

TEST(Scenario, TippedBackwardItTakesOverHalfASecondToLieDown) {
  ExpectSlowTip("tip-backward", -1.0);
}

TEST(Scenario, PokeFromBehindKnocksItOverForwards) {
  // On the paper's time scale a stand-up from the front or back is slow enough to be seen: at
  // least 0.2 s from its start to upright (0.05 s with real gravity).
  ExpectPokeFallAndRecovery(
      "poke-back", [](const Sample& s) { return s.pitch_deg > 60.0; }, 0.2);
}

TEST(Scenario, PokeFromTheFrontKnocksItOverBackwards) {
  ExpectPokeFallAndRecovery(
      "poke-front", [](const Sample& s) { return s.pitch_deg < -60.0; }, 0.2);
}

TEST(Scenario, PokeOnTheLeftTipsItToItsRight) {
  // It rolls onto its front or back or ends leaning on a side; up again from the lean in 0.17 s.
  ExpectPokeFallAndRecovery(
      "poke-left", [](const Sample& s) { return s.roll_deg > 60.0; }, 0.0);
}

TEST(Scenario, PokeOnTheRightTipsItToItsLeft) {
  ExpectPokeFallAndRecovery(
      "poke-right", [](const Sample& s) { return s.roll_deg < -60.0; }, 0.0);
}

// Dropped upside down (with several seeds' small tilts), the Kobito never comes to rest upside
// down or on a side: when it starts to stand up it lies on its front or back.
TEST(Scenario, UpsideDownSettlesOnFrontOrBackThenStandsUp) {
  for (std::uint64_t seed : {0, 1, 2, 3, 4, 5}) {
    auto run = RunScenario("upside-down", 15.0, seed);
    bool stood_up = false;
    for (size_t i = 1; i < run.size(); ++i) {
      const Sample &before = run[i - 1], &now = run[i];
      if (before.kobito.ai.posture == Posture::kSettle &&
          now.kobito.ai.posture == Posture::kStandup) {
        EXPECT_LT(std::abs(before.roll_deg), 20.0) << "seed " << seed << ": rested on a side";
        EXPECT_GT(std::abs(before.pitch_deg), 60.0) << "seed " << seed;
        EXPECT_LT(std::abs(before.pitch_deg), 120.0) << "seed " << seed << ": rested upside down";
      }
      stood_up |= before.kobito.ai.posture == Posture::kStandup &&
                  now.kobito.ai.posture == Posture::kNormal;
    }
    EXPECT_TRUE(stood_up) << "seed " << seed;
    EXPECT_EQ(run.back().kobito.ai.posture, Posture::kNormal) << "seed " << seed;
  }
}

TEST(Scenario, UntouchedKobitoStaysUprightWithin1cmFor60s) {
  auto run = RunScenario("stand", 60.0);
  const glm::dvec3 start = run.front().kobito.T_table_body.p;
  double worst_m = 0.0, worst_tilt = 0.0;
  for (const Sample& s : run) {
    worst_m = std::max(worst_m, glm::length(s.kobito.T_table_body.p - start));
    worst_tilt = std::max({worst_tilt, std::abs(s.pitch_deg), std::abs(s.roll_deg)});
    ASSERT_EQ(s.kobito.ai.posture, Posture::kNormal) << "t = " << s.t_s;
  }
  EXPECT_LT(worst_m, 0.01);
  EXPECT_LT(worst_tilt, 5.0);
  testing::Test::RecordProperty("drift_mm", std::to_string(worst_m * 1000));
}

TEST(Scenario, TrioKobitosStayOnTheTable) {
  const DefaultData& d = DefaultData::Get();
  for (int id = 0; id < 3; ++id) {
    for (const Sample& s : RunScenario("trio", 30.0, 0, id)) {
      ASSERT_LT(std::abs(s.kobito.T_table_body.p.x), d.world.table_size_m.x / 2)
          << id << " at " << s.t_s;
      ASSERT_LT(std::abs(s.kobito.T_table_body.p.z), d.world.table_size_m.z / 2)
          << id << " at " << s.t_s;
      ASSERT_GT(s.kobito.T_table_body.p.y, -0.01) << id << " at " << s.t_s;
    }
  }
}

}  // namespace
}  // namespace kobito::sim
