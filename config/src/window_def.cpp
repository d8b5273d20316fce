#include "kobito/config/window_def.hpp"

#include <glm/geometric.hpp>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

// The bounds of window.toml's quantities, in one place.
Range Channel() { return Between(0.0, 1.0); }                           // of a colour
Range Metres() { return {.min = 0.0, .max = 10.0, .min_open = true}; }  // m

}  // namespace

std::filesystem::path DefaultWindowFile() { return DefaultDataDir() / "window.toml"; }

Result<WindowDef> LoadWindowDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultWindowFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  WindowDef s;
  TableReader window = root.Table("window");
  s.title = window.String("title");
  s.fullscreen = window.Bool("fullscreen");
  s.monitor = window.Integer("monitor", Between(0, 15));
  const glm::dvec2 size = window.Vec2("size_px");
  if (window.ok() && !(size.x >= 64 && size.y >= 64 && size.x <= 16384 && size.y <= 16384))
    window.Error("size_px", "width and height must be 64..16384 pixels");
  s.size_px = glm::ivec2(size);
  s.vsync = window.Bool("vsync");

  TableReader look = root.Table("look");
  s.kobito_colours = look.Vec3List("kobito_colours", Channel());
  if (look.ok() && s.kobito_colours.empty())
    look.Error("kobito_colours", "give at least one colour");
  s.ambient = look.Number("ambient", Between(0.0, 1.0));
  const glm::dvec3 light = look.Vec3("light_dir", Between(-1e3, 1e3));
  if (look.ok() && !(light.y > 0.05 * glm::length(light)))
    look.Error("light_dir", "the light must be above the table (y > 0)");
  if (look.ok()) s.light_dir = glm::normalize(light);

  TableReader shadow = root.Table("shadow");
  s.map_px = shadow.Integer("map_px", Between(256, 8192));
  s.softness_m = shadow.Number("softness_m", Between(0.0, 0.05));
  s.darkness = shadow.Number("darkness", Between(0.0, 1.0));
  s.can_casts = shadow.Bool("can_casts");

  TableReader clip = root.Table("clip");
  s.near_m = clip.Number("near_m", Metres());
  s.far_m = clip.Number("far_m", {.min = 0.0, .max = 1e4, .min_open = true});
  if (clip.ok() && !(s.far_m > s.near_m)) clip.Error("far_m", "must be greater than near_m");

  TableReader overlay = root.Table("overlay");
  s.line_px = overlay.Number("line_px", Between(0.5, 20.0));
  s.table_axis_m = overlay.Number("table_axis_m", Metres());
  s.can_axis_m = overlay.Number("can_axis_m", Metres());
  s.tag_colour = overlay.Vec3("tag_colour", Channel());
  s.floor_shape_colour = overlay.Vec3("floor_shape_colour", Channel());
  s.can_shape_colour = overlay.Vec3("can_shape_colour", Channel());
  s.guide_missing_colour = overlay.Vec3("guide_missing_colour", Channel());
  s.guide_covered_colour = overlay.Vec3("guide_covered_colour", Channel());
  s.guide_shade = overlay.Number("guide_shade", Between(0.0, 1.0));
  s.guide_flash_px = overlay.Number("guide_flash_px", {.min = 0.0, .max = 256.0, .min_open = true});

  if (auto err = doc->Finish()) return std::unexpected(*err);
  return s;
}

}  // namespace kobito
