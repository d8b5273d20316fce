// Simulation scenarios (config/default/scenarios.toml): spawns, scripted cans, crowds.
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito {

// seek_can: the character AI; stand: posture control only (a target for pokes); limp: no control
// at all, the posture states still tracked (what gravity and contacts alone do).
enum class Behaviour { kSeekCan, kStand, kLimp };
enum class CanMode { kDynamic, kKinematic };

struct KobitoSpawnDef {
  glm::dvec3 p_m{0.0};  // body-frame origin (the feet) in the table frame
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;  // Roty(yaw) Rotz(roll) Rotx(pitch)
  Behaviour behaviour = Behaviour::kSeekCan;
};

struct WaypointDef {
  double t_s = 0.0;
  glm::dvec3 p_m{0.0};
};

struct CanSpawnDef {
  CanMode mode = CanMode::kDynamic;
  glm::dvec3 p_m{0.0};                 // centre of the cube
  std::vector<WaypointDef> waypoints;  // kinematic only; times strictly increasing
};

struct CrowdDef {
  int count = 100;  // default for --count
  double spacing_m = 0.15;
  int kobitos_per_can = 10;
};

struct ScenarioDef {
  std::string name;
  std::string description;
  double seconds = 10.0;
  std::vector<KobitoSpawnDef> kobitos;
  std::vector<CanSpawnDef> cans;
  std::optional<CrowdDef> crowd;  // generates kobitos and cans at start
};

struct ScenarioSet {
  double jitter_mm = 0.0;
  double jitter_deg = 0.0;
  std::vector<ScenarioDef> scenarios;  // in file order

  // The scenario called `name`, or an error listing the known names.
  Result<const ScenarioDef*> Find(const std::string& name) const;
};

Result<ScenarioSet> LoadScenarioSet(const std::filesystem::path& file);

}  // namespace kobito
