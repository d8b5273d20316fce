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
    return state_;
  }
  // Since the previous measurement (frames without one may lie between).
  const double dt_m = double(stamp_ns - last_raw_ns_) * 1e-9;
  const bool restart = !state_.ever_seen || !state_.tracked || dt_m <= 0;
  if (restart) {
    state_.T_table_can = *measured;
    dp_ = dr_ = glm::dvec3(0);
  } else {
    // Derivatives from consecutive raw measurements (as the One Euro paper's own code does; the
    // filtered value lags and would inflate them), smoothed at the derivative cut-off.
    const double a_d = Alpha(settings_.derivative_cutoff_hz, dt_m);
    dp_ += a_d * ((measured->p - last_raw_.p) / dt_m - dp_);
    glm::dquat q_meas = measured->q;
    if (glm::dot(q_meas, last_raw_.q) < 0) q_meas = -q_meas;
    dr_ += a_d * (RotationVector(q_meas * glm::conjugate(last_raw_.q)) / dt_m - dr_);
    // The value, at a cut-off that grows with speed.
    const double a_p = Alpha(settings_.min_cutoff_hz + settings_.beta * glm::length(dp_), dt_m);
    state_.T_table_can.p += a_p * (measured->p - state_.T_table_can.p);
    if (glm::dot(q_meas, state_.T_table_can.q) < 0) q_meas = -q_meas;
    const double a_r = Alpha(settings_.min_cutoff_hz + settings_.beta * glm::length(dr_), dt_m);
    state_.T_table_can.q = glm::normalize(glm::slerp(state_.T_table_can.q, q_meas, a_r));
  }
  last_raw_ = *measured;
  last_raw_ns_ = stamp_ns;
  state_.v_m_s = dp_;
  state_.w_rad_s = dr_;
  state_.ever_seen = true;
  state_.tracked = true;
  state_.unseen_s = 0;
  state_.held = state_.T_table_can.p.y > resting_height_m_ + settings_.held_above_m;
  return state_;
}

}  // namespace kobito::tracking
