#include "kobito/config/world_def.hpp"

#include <algorithm>

#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

SurfaceDef ReadSurface(TableReader t) {
  SurfaceDef s;
  s.friction = t.Number("friction", NonNegative());
  s.restitution = t.Number("restitution", Between(0.0, 1.0));
  s.collision_margin_m = t.Number("collision_margin_m", Between(0.0, 0.01));
  return s;
}

CouplingDef ReadCoupling(TableReader t) {
  CouplingDef c;
  c.static_friction = t.Number("static_friction", Positive());
  c.sliding_friction = t.Number("sliding_friction", Positive());
  if (t.ok() && c.sliding_friction > c.static_friction)
    t.Error("sliding_friction", "must be <= static_friction (a sliding can does not grip harder)");
  c.apparent_mass_kg = t.Number("apparent_mass_kg", Positive());
  c.follow_lag_s = t.Number("follow_lag_s", Between(0.0, 1.0));
  c.depart_m = t.Number("depart_m", Positive());
  c.depart_lag_s = t.Number("depart_lag_s", Between(0.0, 1.0));
  c.depart_s = t.Number("depart_s", NonNegative());
  c.lift_m = t.Number("lift_m", Positive());
  c.tilt_deg = t.Number("tilt_deg", {.min = 0.0, .max = 45.0, .min_open = true});
  c.stale_s = t.Number("stale_s", Positive());
  c.rest_speed_m_s = t.Number("rest_speed_m_s", Positive());
  c.resume_s = t.Number("resume_s", NonNegative());
  return c;
}

}  // namespace

Result<WorldDef> LoadWorldDef(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  WorldDef w;
  TableReader step = root.Table("step");
  w.tick_hz = step.Integer("tick_hz", Between(1, 1000));
  w.substeps = step.Integer("substeps", Between(1, 64));
  w.solver_iterations = step.Integer("solver_iterations", Between(1, 1000));
  w.split_impulse_threshold_m = step.Number("split_impulse_threshold_m", NonNegative());
  TableReader table = root.Table("table");
  w.table_size_m = table.Vec3("size_m");
  if (table.ok() && !(w.table_size_m.x > 0 && w.table_size_m.y > 0 && w.table_size_m.z > 0))
    table.Error("size_m", "every size must be > 0");
  w.table = ReadSurface(table);
  TableReader can = root.Table("can");
  w.can_size_m = can.Number("size_m", Positive());
  w.can_mass_kg = can.Number("mass_kg", Positive());
  w.can = ReadSurface(can);
  TableReader limits = root.Table("limits");
  w.max_speed_m_s = limits.Number("speed_m_s", Positive());
  w.max_angular_speed_rad_s = limits.Number("angular_speed_rad_s", Positive());
  w.fallen_below_m = limits.Number("fallen_below_m", {.max = 0.0, .max_open = true});
  TableReader coupling = root.Table("coupling");
  w.coupling = ReadCoupling(coupling);
  if (coupling.ok() && can.ok() && w.coupling.apparent_mass_kg < w.can_mass_kg)
    coupling.Error("apparent_mass_kg", "must be >= can.mass_kg (the drive never lightens the can)");
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return w;
}

}  // namespace kobito
