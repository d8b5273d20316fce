#include "kobito/animation/state_map.hpp"

#include <cmath>

#include "kobito/config/tilt.hpp"

namespace kobito::animation {

void AdvanceGait(GaitPhase& phase, const glm::dquat& q_table_body, const glm::dvec3& v_table_m_s,
                 const glm::dvec3& w_table_rad_s, double dt_s, double stride_m,
                 double turn_radius_m) {
  const glm::dquat q_body_table = glm::inverse(glm::normalize(q_table_body));
  const glm::dvec3 v_body = q_body_table * v_table_m_s;
  const double turn_m_s = std::abs((q_body_table * w_table_rad_s).y) * turn_radius_m;
  phase.x += v_body.x * dt_s / stride_m;
  phase.z += (v_body.z + turn_m_s) * dt_s / stride_m;
  phase.x -= std::floor(phase.x);
  phase.z -= std::floor(phase.z);
  // x - floor(x) can round up to exactly 1 for a tiny negative x.
  if (phase.x >= 1.0) phase.x = 0.0;
  if (phase.z >= 1.0) phase.z = 0.0;
}

KPoint StateToK(const GaitPhase& phase, const glm::dquat& q_table_body) {
  const Tilt tilt = TiltOf(q_table_body);
  KPoint k{};
  k[kX] = phase.x;
  k[kZ] = phase.z;
  k[kThetaX] = tilt.pitch_rad;
  k[kThetaZ] = tilt.roll_rad;
  return k;
}

}  // namespace kobito::animation
