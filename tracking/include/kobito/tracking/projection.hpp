// Projection through the camera model, and pose helpers, in the conventions of
// kobito/config/tracking_def.hpp (CameraModel).
#pragma once

#include <glm/vec2.hpp>

#include "kobito/config/types.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

// Pixel of a point in the camera frame (z > 0), distortion applied.
glm::dvec2 Project(const CameraModel& camera, const glm::dvec3& p_camera);

// T_b_a from T_a_b.
Pose Inverse(const Pose& T_a_b);

// Angle of the rotation between two orientations, radians in [0, pi].
double AngleBetween(const glm::dquat& a, const glm::dquat& b);

}  // namespace kobito::tracking
