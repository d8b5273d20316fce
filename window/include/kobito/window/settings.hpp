// The Kobito Window's settings (docs/kobito-window.md): config/default/window.toml, and the
// display mapping through which the window shows the drawn image (the site calibration's
// [display], docs/calibration.md).
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "kobito/config/display_mapping.hpp"
#include "kobito/config/error.hpp"

namespace kobito::runtime {

// config/default/window.toml.
struct WindowSettings {
  // [window]
  std::string title = "Kobito Window";
  bool fullscreen = false;
  int monitor = 0;                // fullscreen: index into the connected monitors (0: primary)
  glm::ivec2 size_px{1280, 720};  // windowed: the window's initial size; resizable
  bool vsync = true;
  // [look]
  std::vector<glm::dvec3> kobito_colours{{0.15, 0.75, 0.20}};  // sRGB 0..1, by KobitoDraw::colour
  double ambient = 0.45;                                       // unlit share of a colour
  glm::dvec3 light_dir{0.28, 0.94, 0.19};  // unit, towards the light, table frame
  // [shadow]
  int map_px = 2048;          // shadow map edge, texels
  double softness_m = 0.004;  // penumbra radius on the table
  double darkness = 0.5;      // share of the light a full shadow takes from the table
  bool can_casts = true;      // the can proxy casts a shadow too
  // [clip]
  double near_m = 0.02, far_m = 10.0;  // camera clip planes
  // [overlay] (the debug overlay; colours sRGB 0..1)
  double line_px = 2.0;                           // outline, axis and wireframe thickness
  double table_axis_m = 0.10, can_axis_m = 0.06;  // length of the drawn frame axes
  glm::dvec3 tag_colour{1.0, 0.85, 0.0};
  glm::dvec3 floor_shape_colour{0.0, 0.9, 0.9};  // CharacterDef::floor_contact
  glm::dvec3 can_shape_colour{1.0, 0.3, 0.9};    // CharacterDef::can_contact
  // The calibration guide's regions: shaded from missing (nothing captured) to covered.
  glm::dvec3 guide_missing_colour{0.9, 0.1, 0.1};
  glm::dvec3 guide_covered_colour{0.1, 0.85, 0.2};
  double guide_shade = 0.35;  // the shading's opacity over the camera image
  double guide_flash_px = 0;  // the border flashed on a capture: its width
  // Not in window.toml: the site calibration's [display] mapping (ApplyDisplay in
  // kobito/runtime/installation.hpp); the letterbox without a site file.
  DisplayMapping display;
};

// Reads window.toml; errors name file:line and field (unknown fields are errors).
Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file);

}  // namespace kobito::runtime
