// The gait a visitor sees, read off the animators as the state log records them: walking shows at
// most 3 gait cycles a second and running at most 5 (six or more drawn frames a cycle at
// 30 frames/s), and turning on the spot steps.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "../sim/sim_fixture.hpp"
#include "kobito/runtime/kobito_poses.hpp"

namespace kobito::runtime {
namespace {

struct ActionGait {
  double seconds = 0.0, cycles = 0.0, metres = 0.0;
};

// Per action of Kobito 0: time spent, gait cycles shown (the current set's z phase), distance.
std::map<std::string, ActionGait> GaitOf(const std::string& scenario, double seconds) {
  const sim::DefaultData& d = sim::DefaultData::Get();
  auto s = d.scenarios.Find(scenario);
  EXPECT_TRUE(s);
  auto run = sim::ScenarioRun::Create(d.world, d.character, d.scenarios, **s, {});
  EXPECT_TRUE(run);
  static const auto animation =
      animation::LoadCharacterAnimation(DefaultDataDir(), d.character.name);
  EXPECT_TRUE(animation) << animation.error().message();
  KobitoPoses poses(*animation);
  std::map<std::string, ActionGait> out;
  double last_z = 0.0;
  std::string last_action, last_set;
  glm::dvec3 last_p = run->world().kobito(0).T_table_body.p;
  for (int i = 0; i < int(seconds * d.world.tick_hz); ++i) {
    run->Tick();
    poses.Update(run->world());
    const std::string action(ActionName(run->world().kobito(0).ai.action));
    const animation::Animator& a = poses.animator(0);
    const double z = a.k()[animation::kZ];
    const glm::dvec3 p = run->world().kobito(0).T_table_body.p;
    if (action == last_action && a.set_name() == last_set) {
      ActionGait& g = out[action];
      g.seconds += d.world.tick_s();
      g.cycles += std::abs(std::remainder(z - last_z, 1.0));
      g.metres += std::hypot(p.x - last_p.x, p.z - last_p.z);
    }
    last_z = z, last_action = action, last_set = a.set_name(), last_p = p;
  }
  return out;
}

TEST(Gait, WalkingAndRunningShowFewEnoughCyclesASecondToBeSeen) {
  for (const char* scenario : {"push", "trio"}) {
    const auto gait = GaitOf(scenario, 20.0);
    for (const auto& [action, limit] :
         std::map<std::string, double>{{"walk", 3.0}, {"run", 5.0}, {"push", 3.0}}) {
      if (!gait.contains(action)) continue;
      const ActionGait& g = gait.at(action);
      EXPECT_LE(g.cycles / g.seconds, limit) << scenario << ": " << action << " over " << g.seconds
                                             << " s at " << g.metres / g.seconds << " m/s";
      testing::Test::RecordProperty(std::string(scenario) + "_" + action + "_cycles_per_s",
                                    std::to_string(g.cycles / g.seconds));
    }
    ASSERT_TRUE(gait.contains("walk")) << scenario << " never walked";
  }
}

TEST(Gait, TurningOnTheSpotSteps) {
  const auto gait = GaitOf("push", 20.0);
  ASSERT_TRUE(gait.contains("turn_right")) << "the push scenario starts by turning";
  const ActionGait& g = gait.at("turn_right");
  EXPECT_LT(g.metres / g.seconds, 0.01) << "turning on the spot";
  EXPECT_GT(g.cycles / g.seconds, 0.2) << "the feet step while it turns";
}

}  // namespace
}  // namespace kobito::runtime
