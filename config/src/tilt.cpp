#include "kobito/config/tilt.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_access.hpp>

namespace kobito {

Tilt TiltOf(const glm::dquat& q) {
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(q));  // m[column][row]
  auto r = [&](int row, int col) { return m[col][row]; };
  return {.pitch_rad = std::atan2(-r(1, 2), r(1, 1)),
          .roll_rad = std::asin(std::clamp(r(1, 0), -1.0, 1.0)),
          .yaw_rad = std::atan2(-r(2, 0), r(0, 0))};
}

glm::dquat FromTilt(const Tilt& t) {
  const glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  return glm::angleAxis(t.yaw_rad, y) * glm::angleAxis(t.roll_rad, z) *
         glm::angleAxis(t.pitch_rad, x);
}

}  // namespace kobito
