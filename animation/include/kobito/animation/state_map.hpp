// The map F from a rigid body's state to a point of the keyframe space K (shared/METHOD.md eq. 2).
//   (x, z) = S - floor(S), S = sum over ticks of R^-1 v dt / stride: the body-frame displacement
//            in gait cycles, so the gait phase advances with distance travelled and feet do not
//            slide. x is sideways (to the character's left), z forwards. One phase per keyframe
//            set, because each set has its own stride.
//   theta_x, theta_z: pitch and roll with R = Roty(yaw) Rotz(roll) Rotx(pitch) (kobito::TiltOf).
// Deterministic: the phase is a plain sum, wrapped into [0, 1) every tick.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "kobito/animation/keyframe_set.hpp"

namespace kobito::animation {

// Gait phase of one keyframe set, in cycles, each in [0, 1).
struct GaitPhase {
  double x = 0.0;
  double z = 0.0;
};

// Adds one tick of motion: the table-frame velocity v_table_m_s (m/s) of a body with orientation
// q_table_body, over dt_s seconds, for a set whose gait cycle is stride_m metres long. Turning
// about its own up axis (w_table_rad_s, table frame) steps too: the feet, turn_radius_m from the
// axis, travel |w| turn_radius_m per second, added to z (0: turning does not step).
void AdvanceGait(GaitPhase& phase, const glm::dquat& q_table_body, const glm::dvec3& v_table_m_s,
                 const glm::dvec3& w_table_rad_s, double dt_s, double stride_m,
                 double turn_radius_m);

// The point of K for a phase and an orientation.
KPoint StateToK(const GaitPhase& phase, const glm::dquat& q_table_body);

}  // namespace kobito::animation
