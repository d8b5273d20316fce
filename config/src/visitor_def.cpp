#include "kobito/config/visitor_def.hpp"

#include <fmt/format.h>

#include <cmath>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

// The bounds of visitor.toml's quantities (a hand over a table), in one place; the table's own
// size bounds the can's positions further.
Range Position() { return Between(-10.0, 10.0); }                       // m, table frame
Range Length() { return {.min = 0.0, .max = 10.0, .min_open = true}; }  // m
Range Speed() { return {.min = 0.0, .max = 100.0, .min_open = true}; }  // m/s
Range Seconds() { return Between(0.0, 3600.0); }                        // s

}  // namespace

std::filesystem::path DefaultVisitorFile() { return DefaultDataDir() / "visitor.toml"; }

Result<VisitorDef> LoadVisitorDef(const std::filesystem::path& file, const DemoGeometry& geometry) {
  auto doc = LoadTomlOver(DefaultVisitorFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  VisitorDef d;
  d.seed = std::uint64_t(root.Integer("seed", Between(0, 2147483647)));

  TableReader can = root.Table("can");
  d.can_start_m = can.Vec2("start_m", Position());
  d.area_min_m = can.Vec2("area_min_m", Position());
  d.area_max_m = can.Vec2("area_max_m", Position());
  // The can's centre stays half an edge inside the table top, so the whole can is on it.
  const glm::dvec2 half = geometry.table_size_m / 2.0 - geometry.can_size_m / 2;
  auto on_table = [&](glm::dvec2 p) { return std::abs(p.x) <= half.x && std::abs(p.y) <= half.y; };
  if (can.ok() && !(d.area_min_m.x < d.area_max_m.x && d.area_min_m.y < d.area_max_m.y))
    can.Error("area_max_m", "must be above area_min_m in x and z");
  if (can.ok() && !(on_table(d.area_min_m) && on_table(d.area_max_m)))
    can.Error("area_min_m", fmt::format("the area must keep the can on the table (|x| <= {:.3f}, "
                                        "|z| <= {:.3f} m)",
                                        half.x, half.y));
  if (can.ok() && !on_table(d.can_start_m)) can.Error("start_m", "the can must start on the table");

  TableReader timing = root.Table("timing");
  d.first_visit_s = timing.Number("first_visit_s", Seconds());
  d.rest_s = timing.Vec2("rest_s", Seconds());
  if (timing.ok() && !(0 < d.rest_s.x && d.rest_s.x <= d.rest_s.y))
    timing.Error("rest_s", "expected [min, max] with 0 < min <= max");

  TableReader carry = root.Table("carry");
  d.carry_height_m = carry.Number("height_m", Length());
  d.carry_speed_m_s = carry.Number("speed_m_s", Speed());
  d.lift_speed_m_s = carry.Number("lift_speed_m_s", Speed());
  const double bottom_margin_m = 0.01;
  if (carry.ok() &&
      d.carry_height_m - geometry.can_size_m / 2 < geometry.kobito_height_m + bottom_margin_m)
    carry.Error("height_m",
                fmt::format("a carried can must clear the Kobitos' heads: its bottom at least "
                            "{:.3f} m up (centre {:.3f} m)",
                            geometry.kobito_height_m + bottom_margin_m,
                            geometry.kobito_height_m + bottom_margin_m + geometry.can_size_m / 2));

  TableReader poke = root.Table("poke");
  d.poke_height_m = poke.Number("height_m", Length());
  d.poke_start_m = poke.Number("start_m", Length());
  d.poke_speed_m_s = poke.Number("speed_m_s", Speed());
  d.poke_reach_m = poke.Number("reach_m", Between(0.0, Length().max));
  d.poke_hold_s = poke.Number("hold_s", Seconds());
  d.retract_speed_m_s = poke.Number("retract_speed_m_s", Speed());
  d.poke_directions = poke.Integer("directions", Between(1, kMaxPokeDirections));
  d.upright_deg = poke.Number("upright_deg", Between(0, 90));
  d.push_room_m = poke.Number("push_room_m", Between(0.0, Length().max));
  if (poke.ok() && d.poke_height_m - geometry.can_size_m / 2 >= geometry.kobito_height_m)
    poke.Error("height_m", fmt::format("the swing must hit the head: the can's bottom below "
                                       "{:.3f} m (centre below {:.3f} m)",
                                       geometry.kobito_height_m,
                                       geometry.kobito_height_m + geometry.can_size_m / 2));
  if (poke.ok() && d.poke_height_m > d.carry_height_m)
    poke.Error("height_m", "must not be above carry.height_m");
  if (poke.ok() && d.poke_start_m <= d.poke_reach_m)
    poke.Error("start_m", "must be beyond reach_m");

  TableReader put = root.Table("put_down");
  d.clearance_m = put.Number("clearance_m", Length());
  d.put_down_candidates = put.Integer("candidates", Between(1, 1000));

  TableReader drag = root.Table("drag");
  d.drag_lift_m = drag.Number("lift_m", Between(0.0, Length().max));
  d.drag_speed_m_s = drag.Number("speed_m_s", Speed());
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
