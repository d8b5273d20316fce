#include "kobito/runtime/sim_data.hpp"

namespace kobito::runtime {

Result<SimData> LoadSimData(const std::filesystem::path& dir) {
  auto world = LoadWorldDef(dir / "world.toml");
  if (!world) return std::unexpected(world.error());
  auto character = LoadCharacterDef(dir / "kobito.toml");
  if (!character) return std::unexpected(character.error());
  auto scenarios = LoadScenarioSet(dir / "scenarios.toml");
  if (!scenarios) return std::unexpected(scenarios.error());
  auto animation = animation::LoadCharacterAnimation(dir, character->name);
  if (!animation) return std::unexpected(animation.error());
  return SimData{*world, *character, *scenarios, std::move(*animation)};
}

}  // namespace kobito::runtime
