// Shared value types: poses and timestamps, in the frames and units of shared/DESIGN.md.
#pragma once

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace kobito {

// Rigid transform T_a_b: maps points from frame b to frame a, p_a = q * p_b + p.
struct Pose {
  glm::dvec3 p{0.0};                 // metres
  glm::dquat q{1.0, 0.0, 0.0, 0.0};  // unit quaternion (w, x, y, z)

  glm::dvec3 operator*(const glm::dvec3& point) const { return q * point + p; }
  Pose operator*(const Pose& o) const { return {q * o.p + p, q * o.q}; }
};

// std::chrono::steady_clock nanoseconds; every value derived from a camera frame keeps its stamp.
using StampNs = std::int64_t;

}  // namespace kobito
