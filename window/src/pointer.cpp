#include "pointer.hpp"

#include <algorithm>
#include <cmath>
#include <glm/matrix.hpp>

#include "kobito/tracking/projection.hpp"

namespace kobito::window {

Letterbox FitImage(glm::ivec2 image_px, glm::ivec2 framebuffer_px) {
  const double scale =
      std::min(framebuffer_px.x / double(image_px.x), framebuffer_px.y / double(image_px.y));
  const glm::ivec2 size(static_cast<int>(image_px.x * scale), static_cast<int>(image_px.y * scale));
  return {(framebuffer_px - size) / 2, size};
}

glm::dmat3 ScreenFromImage(const DisplayMapping& d, glm::ivec2 image_px,
                           glm::ivec2 framebuffer_px) {
  if (framebuffer_px.x <= 0 || framebuffer_px.y <= 0) return glm::dmat3(0.0);
  const glm::dmat3 half(1, 0, 0, 0, 1, 0, 0.5, 0.5, 1);  // pixel centres -> edge positions
  if (d.fill == DisplayMapping::Fill::kHomography) {
    glm::dmat3 m = half * d.screen_from_image * glm::inverse(half);
    // Positive w at the image's centre, so inside is where w > 0 (the shader tests that).
    if ((m * glm::dvec3(glm::dvec2(image_px) / 2.0, 1.0)).z < 0) m = -m;
    return m;
  }
  // The image turned clockwise, then mirrored, in a box of the turned size at the origin.
  const glm::dvec2 img(image_px);
  const bool quarter = d.rotation_deg == 90 || d.rotation_deg == 270;
  const glm::dvec2 turned = quarter ? glm::dvec2(img.y, img.x) : img;
  glm::dmat3 turn(1.0);  // columns: the image's x axis, y axis, origin
  switch (d.rotation_deg) {
    case 90:
      turn = glm::dmat3(0, 1, 0, -1, 0, 0, img.y, 0, 1);
      break;
    case 180:
      turn = glm::dmat3(-1, 0, 0, 0, -1, 0, img.x, img.y, 1);
      break;
    case 270:
      turn = glm::dmat3(0, -1, 0, 1, 0, 0, 0, img.x, 1);
      break;
    default:
      break;
  }
  const bool mirror_x = d.mirror == DisplayMapping::Mirror::kHorizontal;
  const bool mirror_y = d.mirror == DisplayMapping::Mirror::kVertical;
  const glm::dmat3 mirror(mirror_x ? -1 : 1, 0, 0, 0, mirror_y ? -1 : 1, 0, mirror_x ? turned.x : 0,
                          mirror_y ? turned.y : 0, 1);
  glm::dvec2 origin, size;
  if (d.fill == DisplayMapping::Fill::kFit) {
    // FitImage's whole pixels, as the letterbox has always been drawn.
    const Letterbox box = FitImage(glm::ivec2(turned), framebuffer_px);
    origin = box.origin_px, size = box.size_px;
  } else {
    const glm::dvec2 fb(framebuffer_px);
    size = turned * std::max(fb.x / turned.x, fb.y / turned.y);
    origin = (fb - size) / 2.0;
  }
  const glm::dmat3 place(size.x / turned.x, 0, 0, 0, size.y / turned.y, 0, origin.x, origin.y, 1);
  return place * mirror * turn;
}

glm::dvec2 ScreenPosOf(const glm::dmat3& m, glm::dvec2 px) {
  const glm::dvec3 p = m * glm::dvec3(px + 0.5, 1.0);
  return glm::dvec2(p) / p.z;
}

std::optional<glm::dvec2> ImagePixelAt(const glm::dmat3& m, glm::ivec2 image_px,
                                       glm::dvec2 framebuffer_pos) {
  if (!(std::abs(glm::determinant(m)) > 0)) return std::nullopt;
  const glm::dvec3 p = glm::inverse(m) * glm::dvec3(framebuffer_pos, 1.0);
  if (!(p.z > 0)) return std::nullopt;
  const glm::dvec2 image_pos = glm::dvec2(p) / p.z;
  if (!(image_pos.x >= 0 && image_pos.y >= 0 && image_pos.x < image_px.x &&
        image_pos.y < image_px.y))
    return std::nullopt;
  return image_pos - 0.5;
}

// Newton's method on tracking::Project, so a pointer lands exactly where the same model draws.
std::optional<glm::dvec2> UndistortPixel(const CameraModel& c, glm::dvec2 px) {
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

std::optional<glm::dvec3> TableUnderPixel(const CameraModel& camera, const Pose& T_camera_table,
                                          glm::dvec2 px) {
  const std::optional<glm::dvec2> xy = UndistortPixel(camera, px);
  if (!xy) return std::nullopt;
  const Pose T_table_camera = tracking::Inverse(T_camera_table);
  const glm::dvec3 eye = T_table_camera.p;
  const glm::dvec3 dir = T_table_camera.q * glm::dvec3(xy->x, xy->y, 1.0);
  const double t = -eye.y / dir.y;  // along dir, z = 1 in the camera frame
  if (!(std::isfinite(t) && t > 0)) return std::nullopt;
  return eye + t * dir;
}

}  // namespace kobito::window
