#include "kobito/tracking/prop_filter.hpp"

#include <cmath>
#include <numbers>

namespace kobito::tracking {
namespace {

double Alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2 * std::numbers::pi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

// Rotation vector (axis * angle, radians) of the shortest rotation q.
glm::dvec3 RotationVector(glm::dquat q) {
  if (q.w < 0) q = -q;
  const glm::dvec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (s < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(s, q.w) / s);
}

}  // namespace

PropFilter::PropFilter(const PropSettings& settings, double resting_height_m)
    : settings_(settings), resting_height_m_(resting_height_m) {}

const PropState& PropFilter::Update(StampNs stamp_ns, const std::optional<Pose>& measured) {
  const double dt = state_.ever_seen ? double(stamp_ns - state_.stamp_ns) * 1e-9 : 0.0;
  state_.stamp_ns = stamp_ns;
  if (!measured) {
    state_.unseen_s += dt;
    state_.tracked = state_.ever_seen && state_.unseen_s <= settings_.hold_s;
    state_.v_m_s = state_.w_rad_s = glm::dvec3(0);
    dp_ = dr_ = glm::dvec3(0);
    return state_;
  }
  const bool restart = !state_.ever_seen || !state_.tracked || dt <= 0;
  if (restart) {
    state_.T_table_can = *measured;
    dp_ = dr_ = glm::dvec3(0);
  } else {
    // Position.
    const glm::dvec3 dp = (measured->p - state_.T_table_can.p) / dt;
    dp_ += Alpha(settings_.derivative_cutoff_hz, dt) * (dp - dp_);
    const double a_p = Alpha(settings_.min_cutoff_hz + settings_.beta * glm::length(dp_), dt);
    state_.T_table_can.p += a_p * (measured->p - state_.T_table_can.p);
    // Rotation: the same on the rotation from the filtered orientation to the measured one.
    glm::dquat q_meas = measured->q;
    if (glm::dot(q_meas, state_.T_table_can.q) < 0) q_meas = -q_meas;
    const glm::dvec3 delta = RotationVector(q_meas * glm::conjugate(state_.T_table_can.q));
    dr_ += Alpha(settings_.derivative_cutoff_hz, dt) * (delta / dt - dr_);
    const double a_r = Alpha(settings_.min_cutoff_hz + settings_.beta * glm::length(dr_), dt);
    state_.T_table_can.q = glm::normalize(glm::slerp(state_.T_table_can.q, q_meas, a_r));
  }
  state_.v_m_s = dp_;
  state_.w_rad_s = dr_;
  state_.ever_seen = true;
  state_.tracked = true;
  state_.unseen_s = 0;
  state_.held = state_.T_table_can.p.y > resting_height_m_ + settings_.held_above_m;
  return state_;
}

}  // namespace kobito::tracking
