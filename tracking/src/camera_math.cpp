#include <cmath>

#include "kobito/tracking/projection.hpp"

namespace kobito::tracking {

glm::dvec2 Project(const CameraModel& c, const glm::dvec3& p) {
  const double x = p.x / p.z, y = p.y / p.z;
  const auto& [k1, k2, p1, p2, k3] = c.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {c.fx_px * xd + c.cx_px, c.fy_px * yd + c.cy_px};
}

Pose Inverse(const Pose& T) {
  const glm::dquat qi = glm::conjugate(T.q);
  return {-(qi * T.p), qi};
}

double AngleBetween(const glm::dquat& a, const glm::dquat& b) {
  const double d = std::abs(glm::dot(glm::normalize(a), glm::normalize(b)));
  return 2.0 * std::acos(std::min(1.0, d));
}

}  // namespace kobito::tracking
