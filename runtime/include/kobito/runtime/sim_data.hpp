// The data a simulation runs on: the world, the Kobito, the scenarios and the Kobito's animation.
// Shared by `kobito sim` (a data folder) and the installation's commands (installation.toml).
#pragma once

#include <filesystem>

#include "kobito/animation/animator.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/installation_def.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/world_def.hpp"

namespace kobito::runtime {

struct SimData {
  WorldDef world;
  CharacterDef character;
  ScenarioSet scenarios;
  animation::CharacterAnimation animation;
};

// The world, kobito, scenarios and animation files of `files` (an empty `animation`: the
// folder's keyframes/<kobito name>.toml); the first error, located.
Result<SimData> LoadSimData(const DataFiles& files);
// world.toml, kobito.toml, scenarios.toml and keyframes/<kobito>.toml of `dir`.
Result<SimData> LoadSimData(const std::filesystem::path& dir);

}  // namespace kobito::runtime
