#include "pointer.hpp"

#include <algorithm>
#include <cmath>

#include "kobito/tracking/projection.hpp"

namespace kobito::runtime {

Letterbox FitImage(glm::ivec2 image_px, glm::ivec2 framebuffer_px) {
  const double scale =
      std::min(framebuffer_px.x / double(image_px.x), framebuffer_px.y / double(image_px.y));
  const glm::ivec2 size(static_cast<int>(image_px.x * scale), static_cast<int>(image_px.y * scale));
  return {(framebuffer_px - size) / 2, size};
}

std::optional<glm::dvec2> ImagePixelAt(const Letterbox& box, glm::ivec2 image_px,
                                       glm::dvec2 framebuffer_pos) {
  if (box.size_px.x <= 0 || box.size_px.y <= 0) return std::nullopt;
  // The blit maps the drawn rectangle linearly onto the image's pixel edges.
  const glm::dvec2 image_pos = (framebuffer_pos - glm::dvec2(box.origin_px)) *
                               glm::dvec2(image_px) / glm::dvec2(box.size_px);
  if (!(image_pos.x >= 0 && image_pos.y >= 0 && image_pos.x < image_px.x &&
        image_pos.y < image_px.y))
    return std::nullopt;
  return image_pos - 0.5;
}

// Newton's method on tracking::Project, so a pointer lands exactly where the same model draws.
std::optional<glm::dvec2> UndistortPixel(const tracking::CameraModel& c, glm::dvec2 px) {
  if (!(std::isfinite(px.x) && std::isfinite(px.y))) return std::nullopt;
  auto project = [&](glm::dvec2 xy) { return tracking::Project(c, {xy.x, xy.y, 1.0}); };
  glm::dvec2 xy((px.x - c.cx_px) / c.fx_px, (px.y - c.cy_px) / c.fy_px);
  constexpr double kStep = 1e-7;
  for (int i = 0; i < 30; ++i) {
    const glm::dvec2 at = project(xy);
    const glm::dvec2 r = at - px;
    if (std::abs(r.x) < 1e-6 && std::abs(r.y) < 1e-6) return xy;
    const glm::dvec2 dx = (project(xy + glm::dvec2(kStep, 0)) - at) / kStep;
    const glm::dvec2 dy = (project(xy + glm::dvec2(0, kStep)) - at) / kStep;
    const double det = dx.x * dy.y - dy.x * dx.y;
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    xy -= glm::dvec2(dy.y * r.x - dy.x * r.y, -dx.y * r.x + dx.x * r.y) / det;
  }
  return std::nullopt;
}

std::optional<glm::dvec3> TableUnderPixel(const tracking::CameraModel& camera,
                                          const Pose& T_camera_table, glm::dvec2 px) {
  const std::optional<glm::dvec2> xy = UndistortPixel(camera, px);
  if (!xy) return std::nullopt;
  const Pose T_table_camera = tracking::Inverse(T_camera_table);
  const glm::dvec3 eye = T_table_camera.p;
  const glm::dvec3 dir = T_table_camera.q * glm::dvec3(xy->x, xy->y, 1.0);
  const double t = -eye.y / dir.y;  // along dir, z = 1 in the camera frame
  if (!(std::isfinite(t) && t > 0)) return std::nullopt;
  return eye + t * dir;
}

}  // namespace kobito::runtime
