// Pitch and roll of a body, as the keyframe space and the character AI read them
// (shared/METHOD.md, eq. 2): R = Roty(yaw) * Rotz(roll) * Rotx(pitch) with column vectors,
// yaw outermost, so pitch and roll are relative to the character's own heading.
//   pitch = theta_x > 0: tilted forward (the forward axis z dips)
//   roll  = theta_z > 0: tilted to the character's right (its up axis leans towards -x)
// Body frame y up, z forward, x to the left. Shared by sim/ and animation/.
#pragma once

#include <glm/gtc/quaternion.hpp>

namespace kobito {

struct Tilt {
  double pitch_rad = 0.0;  // theta_x in [-pi, pi]
  double roll_rad = 0.0;   // theta_z in [-pi/2, pi/2]
  double yaw_rad = 0.0;    // theta_y in [-pi, pi]
};

// R10 = sin(roll), pitch = atan2(-R12, R11), yaw = atan2(-R20, R00) (row, column from 0).
Tilt TiltOf(const glm::dquat& q_table_body);

// Roty(yaw) * Rotz(roll) * Rotx(pitch) as a quaternion.
glm::dquat FromTilt(const Tilt& t);

}  // namespace kobito
