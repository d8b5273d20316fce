// What `kobito demo`, `kobito run` and `kobito replay` load from an installation config
// (installation.toml, docs/installation.md): the simulation's data and the tracking config, from
// the same files everywhere.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>

#include "kobito/config/installation_def.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::runtime {

struct Installation {
  InstallationDef def;
  SimData sim;
  tracking::TrackingDef tracking;

  glm::dvec2 table_top_m() const { return {sim.world.table_size_m.x, sim.world.table_size_m.z}; }
};

// Reads the config (empty: DefaultInstallationFile()) and the data files it names; the first
// error names file:line: field.
Result<Installation> LoadInstallation(const std::filesystem::path& config);

// The config's log: console and the rotating file. The file's path is logged first.
Result<Logger> OpenLog(const InstallationDef& def);

}  // namespace kobito::runtime
