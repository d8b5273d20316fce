// The demo's scripted visitor (config/default/visitor.toml, docs/demo.md): when and how a hand
// picks the can up, pokes a Kobito with it and puts it down. Every value is the file's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>

#include "kobito/config/error.hpp"

namespace kobito {

// What the demo world knows of the table, the can and the Kobitos (world.toml, kobito.toml).
struct DemoGeometry {
  glm::dvec2 table_size_m{0.0};  // the table top's width (x) and depth (z)
  double can_size_m = 0.0;       // the cube's edge; resting, its centre is half of it up
  double kobito_height_m = 0.0;
};

// The visitor's script (visitor.toml). Positions are the can's centre in the table frame: x, z on
// the table top, heights y above it.
struct VisitorDef {
  std::uint64_t seed = 0;
  glm::dvec2 can_start_m{0.0};                  // x, z where the can rests at the start
  glm::dvec2 area_min_m{0.0}, area_max_m{0.0};  // x, z: where the visitor moves the can
  double first_visit_s = 0.0;
  glm::dvec2 rest_s{0.0};  // the can rests between visits for a time uniform in [min, max]
  double carry_height_m = 0.0;
  double carry_speed_m_s = 0.0;
  double lift_speed_m_s = 0.0;  // picking up, lowering, raising
  double poke_height_m = 0.0;
  double poke_start_m = 0.0;  // the swing starts this far from the Kobito (horizontally)
  double poke_speed_m_s = 0.0;
  double poke_reach_m = 0.0;  // and ends with the can's centre this far from the Kobito's
  double poke_hold_s = 0.0;
  double retract_speed_m_s = 0.0;
  int poke_directions = 0;      // evenly spaced headings a swing may come from
  double upright_deg = 0.0;     // a Kobito tilted further is lying: not poked
  double push_room_m = 0.0;     // table a poked Kobito needs beyond it, in the swing's direction
  double clearance_m = 0.0;     // no Kobito this close (horizontally) where the can is put down
  int put_down_candidates = 0;  // random spots in the area considered for a put-down
  double drag_lift_m = 0.0;     // the pointer drags the can this far above the table
  double drag_speed_m_s = 0.0;  // and moves it at most this fast

  bool operator==(const VisitorDef&) const = default;
};

// Poke directions (poke.directions) a script may ask for at most.
inline constexpr int kMaxPokeDirections = 64;

// The embedded default: visitor.toml of DefaultDataDir().
std::filesystem::path DefaultVisitorFile();

// Reads `file` over DefaultVisitorFile() (a field the file leaves out is the default file's);
// errors name file:line: field, including a script that does not fit `geometry`
// (an area off the table, a carry height that would hit the Kobitos' heads).
Result<VisitorDef> LoadVisitorDef(const std::filesystem::path& file, const DemoGeometry& geometry);

}  // namespace kobito
