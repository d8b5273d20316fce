#include "kobito/config/stage_transform.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace kobito {
namespace {

bool Finite(glm::dvec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

}  // namespace

StageTransform StageTransform::Similarity(double angle_rad, double scale, glm::dvec2 t_m,
                                          bool mirrored) {
  const double c = std::cos(angle_rad) * scale, s = std::sin(angle_rad) * scale;
  glm::dmat2 rotation(c, s, -s, c);  // columns: images of stage x and stage y
  const glm::dmat2 flip(1.0, 0.0, 0.0, mirrored ? -1.0 : 1.0);
  return {rotation * flip, t_m};
}

StageTransform StageTransform::FromPose(const Pose& T) {
  const glm::dvec3 x = T.q * glm::dvec3(1, 0, 0), y = T.q * glm::dvec3(0, 1, 0);
  return {glm::dmat2(x.x, x.z, y.x, y.z), {T.p.x, T.p.z}};
}

Pose StageTransform::ToPose(double height_m) const {
  // Stage x and y on the table top; stage z completes a right-handed frame (down or up).
  const glm::dvec3 x = glm::normalize(glm::dvec3(A[0].x, 0, A[0].y));
  const glm::dvec3 y = glm::normalize(glm::dvec3(A[1].x, 0, A[1].y));
  const glm::dquat q = glm::normalize(glm::quat_cast(glm::dmat3(x, y, glm::cross(x, y))));
  return {{t.x, height_m, t.y}, q.w < 0 ? -q : q};
}

Result<void> StageTransform::Check() const {
  const double det = glm::determinant(A);
  if (!(Finite(A[0]) && Finite(A[1]) && Finite(t)))
    return Fail("stage transform", "has a NaN or infinite entry");
  if (!(std::abs(det) >= 1e-3 && std::abs(det) <= 1e3))
    return Fail("stage transform", fmt::format("|det A| = {} is outside 1e-3..1e3", det));
  return {};
}

glm::dvec2 StageTransform::ToStage(glm::dvec2 p_table_xz_m) const {
  return glm::inverse(A) * (p_table_xz_m - t);
}

glm::dvec2 StageTransform::VelocityToStage(glm::dvec2 v_table) const {
  return glm::inverse(A) * v_table;
}

double StageTransform::Stretch() const {
  // Largest eigenvalue of A^T A, in closed form for 2 x 2.
  const glm::dmat2 m = glm::transpose(A) * A;
  const double tr = m[0][0] + m[1][1], det = glm::determinant(m);
  return std::sqrt(tr / 2 + std::sqrt(std::max(0.0, tr * tr / 4 - det)));
}

}  // namespace kobito
