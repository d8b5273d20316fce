// The data a simulation runs on, loaded from a data folder (config/default by default): the world,
// the Kobito, the scenarios and the Kobito's animation. Shared by `kobito sim` and `kobito demo`.
#pragma once

#include <filesystem>

#include "kobito/animation/animator.hpp"
#include "kobito/config/character_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/scenario_def.hpp"
#include "kobito/config/world_def.hpp"

namespace kobito::runtime {

struct SimData {
  WorldDef world;
  CharacterDef character;
  ScenarioSet scenarios;
  animation::CharacterAnimation animation;
};

// world.toml, kobito.toml, scenarios.toml and keyframes/ of `dir`; the first error, located.
Result<SimData> LoadSimData(const std::filesystem::path& dir);

}  // namespace kobito::runtime
