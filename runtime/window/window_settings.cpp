#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "kobito/config/reader.hpp"
#include "kobito/runtime/kobito_window.hpp"

namespace kobito::runtime {

Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  WindowSettings s;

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
  s.kobito_colours = look.Vec3List("kobito_colours");
  if (look.ok() && s.kobito_colours.empty())
    look.Error("kobito_colours", "give at least one colour");
  for (const glm::dvec3& c : s.kobito_colours) {
    if (look.ok() && !(glm::all(glm::greaterThanEqual(c, glm::dvec3(0.0))) &&
                       glm::all(glm::lessThanEqual(c, glm::dvec3(1.0)))))
      look.Error("kobito_colours", "each channel must be 0..1");
  }
  s.ambient = look.Number("ambient", Between(0.0, 1.0));
  const glm::dvec3 light = look.Vec3("light_dir");
  if (look.ok() && !(light.y > 0.05 * glm::length(light)))
    look.Error("light_dir", "the light must be above the table (y > 0)");
  if (look.ok()) s.light_dir = glm::normalize(light);

  TableReader shadow = root.Table("shadow");
  s.map_px = shadow.Integer("map_px", Between(256, 8192));
  s.softness_m = shadow.Number("softness_m", Between(0.0, 0.05));
  s.darkness = shadow.Number("darkness", Between(0.0, 1.0));
  s.can_casts = shadow.Bool("can_casts");

  TableReader clip = root.Table("clip");
  s.near_m = clip.Number("near_m", Positive());
  s.far_m = clip.Number("far_m", Positive());
  if (clip.ok() && !(s.far_m > s.near_m)) clip.Error("far_m", "must be greater than near_m");

  TableReader overlay = root.Table("overlay");
  s.line_px = overlay.Number("line_px", Between(0.5, 20.0));
  s.table_axis_m = overlay.Number("table_axis_m", Positive());
  s.can_axis_m = overlay.Number("can_axis_m", Positive());
  auto colour = [&](std::string_view key) {
    const glm::dvec3 c = overlay.Vec3(key);
    if (overlay.ok() && !(glm::all(glm::greaterThanEqual(c, glm::dvec3(0.0))) &&
                          glm::all(glm::lessThanEqual(c, glm::dvec3(1.0)))))
      overlay.Error(key, "each channel must be 0..1");
    return c;
  };
  s.tag_colour = colour("tag_colour");
  s.floor_shape_colour = colour("floor_shape_colour");
  s.can_shape_colour = colour("can_shape_colour");
  s.guide_missing_colour = colour("guide_missing_colour");
  s.guide_covered_colour = colour("guide_covered_colour");
  s.guide_shade = overlay.Number("guide_shade", Between(0.0, 1.0));

  if (auto err = doc->Finish()) return std::unexpected(*err);
  return s;
}

}  // namespace kobito::runtime
