#include "kobito/config/world_def.hpp"

#include <algorithm>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

// The bounds of world.toml's quantities, a tabletop world's: anything beyond is a typo.
Range Size() { return {.min = 0.0, .max = 10.0, .min_open = true}; }    // m
Range Small() { return {.min = 0.0, .max = 1.0, .min_open = true}; }    // m, of a can or a step
Range Friction() { return Between(0.0, 10.0); }                         // coefficient
Range Seconds() { return Between(0.0, 60.0); }                          // s, of a reaction
Range Speed() { return {.min = 0.0, .max = 100.0, .min_open = true}; }  // m/s
Range Mass() { return {.min = 0.0, .max = 100.0, .min_open = true}; }   // kg

SurfaceDef ReadSurface(TableReader t) {
  SurfaceDef s;
  s.friction = t.Number("friction", Friction());
  s.restitution = t.Number("restitution", Between(0.0, 1.0));
  s.collision_margin_m = t.Number("collision_margin_m", Between(0.0, 0.01));
  return s;
}

CouplingDef ReadCoupling(TableReader t) {
  CouplingDef c;
  c.static_friction = t.Number("static_friction", {.min = 0.0, .max = 10.0, .min_open = true});
  c.sliding_friction = t.Number("sliding_friction", {.min = 0.0, .max = 10.0, .min_open = true});
  if (t.ok() && c.sliding_friction > c.static_friction)
    t.Error("sliding_friction", "must be <= static_friction (a sliding can does not grip harder)");
  c.apparent_mass_kg = t.Number("apparent_mass_kg", Mass());
  c.follow_lag_s = t.Number("follow_lag_s", Between(0.0, 1.0));
  c.depart_m = t.Number("depart_m", Small());
  c.depart_lag_s = t.Number("depart_lag_s", Between(0.0, 1.0));
  c.depart_s = t.Number("depart_s", Seconds());
  c.lift_m = t.Number("lift_m", Small());
  c.tilt_deg = t.Number("tilt_deg", {.min = 0.0, .max = 45.0, .min_open = true});
  c.stale_s = t.Number("stale_s", {.min = 0.0, .max = 60.0, .min_open = true});
  c.rest_speed_m_s = t.Number("rest_speed_m_s", Speed());
  c.resume_s = t.Number("resume_s", Seconds());
  return c;
}

}  // namespace

std::filesystem::path DefaultWorldFile() { return DefaultDataDir() / "world.toml"; }

Result<WorldDef> LoadWorldDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultWorldFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  WorldDef w;
  TableReader step = root.Table("step");
  w.tick_hz = step.Integer("tick_hz", Between(1, 1000));
  w.substeps = step.Integer("substeps", Between(1, 64));
  w.solver_iterations = step.Integer("solver_iterations", Between(1, 1000));
  w.split_impulse_threshold_m = step.Number("split_impulse_threshold_m", Between(0.0, 1.0));
  w.max_catch_up_s = step.Number("max_catch_up_s", {.min = 0.0, .max = 3600.0, .min_open = true});
  TableReader table = root.Table("table");
  w.table_size_m = table.Vec3("size_m", Size());
  w.table = ReadSurface(table);
  TableReader can = root.Table("can");
  w.can_size_m = can.Number("size_m", Small());
  w.can_mass_kg = can.Number("mass_kg", Mass());
  w.can = ReadSurface(can);
  TableReader limits = root.Table("limits");
  w.max_speed_m_s = limits.Number("speed_m_s", Speed());
  w.max_angular_speed_rad_s =
      limits.Number("angular_speed_rad_s", {.min = 0.0, .max = 1e4, .min_open = true});
  w.fallen_below_m = limits.Number("fallen_below_m", {.min = -100.0, .max = 0.0, .max_open = true});
  TableReader coupling = root.Table("coupling");
  w.coupling = ReadCoupling(coupling);
  if (coupling.ok() && can.ok() && w.coupling.apparent_mass_kg < w.can_mass_kg)
    coupling.Error("apparent_mass_kg", "must be >= can.mass_kg (the drive never lightens the can)");
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return w;
}

}  // namespace kobito
