// Shared test scaffolding: the default data, and scenario runs recorded tick by tick.
#pragma once

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/tilt.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/sim/prop_coupling.hpp"
#include "kobito/sim/scenario.hpp"

namespace kobito::sim {

inline constexpr double kDeg = std::numbers::pi / 180.0;

struct DefaultData {
  WorldDef world;
  CharacterDef character;
  ScenarioSet scenarios;

  static const DefaultData& Get() {
    static const DefaultData data = [] {
      DefaultData d;
      auto w = LoadWorldDef(DefaultDataDir() / "world.toml");
      auto c = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
      auto s = LoadScenarioSet(DefaultDataDir() / "scenarios.toml");
      EXPECT_TRUE(w && c && s) << "default data must load";
      d.world = *w;
      d.character = *c;
      d.scenarios = *s;
      return d;
    }();
    return data;
  }
};

// One tick of one Kobito, as a test inspects it.
struct Sample {
  double t_s;
  KobitoView kobito;
  CanView can;  // can 0, if any
  double pitch_deg, roll_deg, yaw_deg;
  std::int64_t resets;  // Kobito resets so far (World::resets)
};

// Runs a scenario for `seconds` and records Kobito `id` (and can 0) after every tick.
// The prop drive's workspace as the runtime gives it to World::EnableDrive: the table top minus
// prop_drive.toml's [safety] margin_m (0.06 m), which the sim does not read.
inline DriveReach DriveReachOf(const WorldDef& world, double margin_m = 0.06) {
  const glm::dvec2 half = glm::dvec2(world.table_size_m.x, world.table_size_m.z) / 2.0 - margin_m;
  return {-half, half};
}

inline std::vector<Sample> RunScenario(const std::string& name, double seconds,
                                       std::uint64_t seed = 0, int id = 0) {
  const DefaultData& d = DefaultData::Get();
  auto scenario = d.scenarios.Find(name);
  EXPECT_TRUE(scenario) << name;
  auto run = ScenarioRun::Create(d.world, d.character, d.scenarios, **scenario, {.seed = seed});
  EXPECT_TRUE(run) << run.error().message();
  std::vector<Sample> out;
  const auto ticks = int(seconds * d.world.tick_hz);
  for (int i = 0; i < ticks; ++i) {
    run->Tick();
    const World& w = run->world();
    const Tilt tilt = TiltOf(w.kobito(id).T_table_body.q);
    out.push_back({w.time_s(), w.kobito(id), w.can_count() ? w.can(0) : CanView{},
                   tilt.pitch_rad / kDeg, tilt.roll_rad / kDeg, tilt.yaw_rad / kDeg,
                   w.resets().kobitos});
  }
  return out;
}

}  // namespace kobito::sim
