// The simulated world (config/default/world.toml): stepping, solver, table, can, limits.
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>

#include "kobito/config/error.hpp"

namespace kobito {

struct SurfaceDef {
  double friction = 0.5;
  double restitution = 0.0;
  double collision_margin_m = 0.001;
};

struct WorldDef {
  int tick_hz = 60;
  int substeps = 4;  // Bullet steps per tick
  int solver_iterations = 20;
  double split_impulse_threshold_m = 0.0001;  // deeper penetrations: split impulse
  glm::dvec3 gravity_m_s2{0.0, -9.81, 0.0};
  glm::dvec3 table_size_m{1.2, 0.03, 0.8};  // top surface at y = 0 of the table frame
  SurfaceDef table;
  double can_size_m = 0.08;  // cube edge
  double can_mass_kg = 0.05;
  SurfaceDef can;
  double max_speed_m_s = 5.0;
  double max_angular_speed_rad_s = 200.0;
  double fallen_below_m = -0.5;

  double tick_s() const { return 1.0 / tick_hz; }
  double substep_s() const { return 1.0 / (tick_hz * substeps); }
};

Result<WorldDef> LoadWorldDef(const std::filesystem::path& file);

}  // namespace kobito
