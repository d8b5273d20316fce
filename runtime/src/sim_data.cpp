#include "kobito/runtime/sim_data.hpp"

namespace kobito::runtime {

Result<SimData> LoadSimData(const DataFiles& files) {
  auto world = LoadWorldDef(files.world);
  if (!world) return std::unexpected(world.error());
  auto character = LoadCharacterDef(files.kobito);
  if (!character) return std::unexpected(character.error());
  auto scenarios = LoadScenarioSet(files.scenarios);
  if (!scenarios) return std::unexpected(scenarios.error());
  auto animation = files.animation.empty()
                       ? animation::LoadCharacterAnimation(files.folder, character->name)
                       : animation::LoadCharacterAnimation(files.animation);
  if (!animation) return std::unexpected(animation.error());
  return SimData{*world, *character, *scenarios, std::move(*animation)};
}

Result<SimData> LoadSimData(const std::filesystem::path& dir) {
  return LoadSimData(DataFiles{.folder = dir,
                               .world = dir / "world.toml",
                               .kobito = dir / "kobito.toml",
                               .scenarios = dir / "scenarios.toml"});
}

}  // namespace kobito::runtime
