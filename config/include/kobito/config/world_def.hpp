// The simulated world (config/default/world.toml): stepping, solver, table, can, limits. Every
// value is the file's.
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>

#include "kobito/config/error.hpp"

namespace kobito {

struct SurfaceDef {
  double friction = 0;
  double restitution = 0;
  double collision_margin_m = 0;

  bool operator==(const SurfaceDef&) const = default;
};

// The prop drive's coupling (docs/prop-coupling.md): the virtual can the Kobitos push, whose
// motion is the actuator's target, and when the drive yields to the tracked can.
struct CouplingDef {
  double static_friction = 0;   // the real can on the table top: breaking loose ...
  double sliding_friction = 0;  // ... and sliding (<= static)
  // The virtual can accelerates like a can this heavy (>= WorldDef::can_mass_kg), while its
  // friction stays the real can's: the margin that keeps the delayed loop from pulsing.
  double apparent_mass_kg = 0;
  double follow_lag_s = 0;    // a target is seen reached this much later (stage + filter)
  double depart_m = 0;        // the tracked can off the commanded one by more than this ...
  double depart_lag_s = 0;    // ... plus the tracked speed times this (the lag's spread) ...
  double depart_s = 0;        // ... for this long (in camera time): yield
  double lift_m = 0;          // centre higher than resting by this: lifted, yield
  double tilt_deg = 0;        // no face within this of level: tipped, yield
  double stale_s = 0;         // no camera frame for this long: yield
  double rest_speed_m_s = 0;  // yielded: slower than this counts as resting ...
  double resume_s = 0;        // ... and resting this long drives again

  bool operator==(const CouplingDef&) const = default;
};

struct WorldDef {
  int tick_hz = 0;
  int substeps = 0;  // Bullet steps per tick
  int solver_iterations = 0;
  double split_impulse_threshold_m = 0;  // deeper penetrations: split impulse
  double max_catch_up_s = 0;     // a longer gap between frames is jumped, not ticked through
  glm::dvec3 table_size_m{0.0};  // top surface at y = 0 of the table frame
  SurfaceDef table;
  double can_size_m = 0;  // the cube's edge ([can] size_m)
  double can_mass_kg = 0;
  SurfaceDef can;
  double max_speed_m_s = 0;
  double max_angular_speed_rad_s = 0;
  double fallen_below_m = 0;
  CouplingDef coupling;

  double tick_s() const { return 1.0 / tick_hz; }
  double substep_s() const { return 1.0 / (tick_hz * substeps); }

  bool operator==(const WorldDef&) const = default;
};

// The embedded default: world.toml of DefaultDataDir().
std::filesystem::path DefaultWorldFile();

// Reads `file` over DefaultWorldFile() (a field the file leaves out is the default file's);
// errors name file:line and field (unknown fields are errors).
Result<WorldDef> LoadWorldDef(const std::filesystem::path& file);

}  // namespace kobito
