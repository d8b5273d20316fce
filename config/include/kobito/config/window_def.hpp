// The Kobito Window's file (config/default/window.toml, docs/kobito-window.md): how the window
// opens, how the Kobitos and their shadows look, the debug overlay. Every value is the file's.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito {

struct WindowDef {
  // [window]
  std::string title;
  bool fullscreen = false;
  int monitor = 0;        // fullscreen: index into the connected monitors (0: primary)
  glm::ivec2 size_px{0};  // windowed: the window's initial size; resizable
  bool vsync = false;
  // [look]
  std::vector<glm::dvec3> kobito_colours;  // sRGB 0..1, by KobitoDraw::colour
  double ambient = 0;                      // unlit share of a colour
  glm::dvec3 light_dir{0.0};               // unit, towards the light, table frame
  // [shadow]
  int map_px = 0;          // shadow map edge, texels
  double softness_m = 0;   // penumbra radius on the table
  double darkness = 0;     // share of the light a full shadow takes from the table
  bool can_casts = false;  // the can proxy casts a shadow too
  // [clip]
  double near_m = 0, far_m = 0;  // camera clip planes
  // [overlay] (the debug overlay; colours sRGB 0..1)
  double line_px = 0;                       // outline, axis and wireframe thickness
  double table_axis_m = 0, can_axis_m = 0;  // length of the drawn frame axes
  glm::dvec3 tag_colour{0.0};
  glm::dvec3 floor_shape_colour{0.0};  // CharacterDef::floor_contact
  glm::dvec3 can_shape_colour{0.0};    // CharacterDef::can_contact
  // The calibration guide's regions: shaded from missing (nothing captured) to covered.
  glm::dvec3 guide_missing_colour{0.0};
  glm::dvec3 guide_covered_colour{0.0};
  double guide_shade = 0;     // the shading's opacity over the camera image
  double guide_flash_px = 0;  // the border flashed on a capture: its width

  bool operator==(const WindowDef&) const = default;
};

// The embedded default: window.toml of DefaultDataDir().
std::filesystem::path DefaultWindowFile();

// Reads `file` over DefaultWindowFile() (a field the file leaves out is the default file's);
// errors name file:line and field (unknown fields are errors).
Result<WindowDef> LoadWindowDef(const std::filesystem::path& file);

}  // namespace kobito
