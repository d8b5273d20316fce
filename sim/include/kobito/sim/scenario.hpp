// A scenario (config/default/scenarios.toml) running in a World: spawns with seeded jitter,
// crowds laid out on a grid, kinematic cans following their waypoints. Shared by `kobito sim`,
// the tests and the benchmarks.
#pragma once

#include <cstdint>

#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/sim/world.hpp"

namespace kobito::sim {

struct ScenarioOptions {
  int count = 0;           // crowd size; 0 takes the scenario's own
  std::uint64_t seed = 0;  // 0: spawns exactly as written; else jittered (deterministically)
};

class ScenarioRun {
 public:
  static Result<ScenarioRun> Create(const WorldDef& world, const CharacterDef& character,
                                    const ScenarioSet& set, const ScenarioDef& scenario,
                                    const ScenarioOptions& options);
  // Moves the kinematic cans along their waypoints over the next tick, then ticks the world.
  void Tick();
  const World& world() const { return world_; }
  // For a driver that moves the cans itself (the demo's tracked can) and ticks the world.
  World& mutable_world() { return world_; }
  const ScenarioDef& scenario() const { return scenario_; }

 private:
  ScenarioRun(World world, ScenarioDef scenario)
      : world_(std::move(world)), scenario_(std::move(scenario)) {}
  World world_;
  ScenarioDef scenario_;  // with the crowd expanded into kobitos and cans
};

// Position of a kinematic can at time t_s: piecewise linear through the waypoints, holding the
// first before it and the last after it; the spawn position when there are none.
glm::dvec3 CanPositionAt(const CanSpawnDef& can, double t_s);

}  // namespace kobito::sim
