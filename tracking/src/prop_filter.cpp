#include "kobito/tracking/prop_filter.hpp"

#include <cmath>

namespace kobito::tracking {
namespace {

// Rotation vector (axis * angle, radians) of the shortest rotation q.
glm::dvec3 RotationVector(glm::dquat q) {
  if (q.w < 0) q = -q;
  const glm::dvec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (s < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(s, q.w) / s);
}

// The rotation of rotation vector r.
glm::dquat Exp(const glm::dvec3& r) {
  const double a = glm::length(r);
  if (a < 1e-12) return glm::normalize(glm::dquat(1, r.x / 2, r.y / 2, r.z / 2));
  return glm::angleAxis(a, r / a);
}

// The gains of one axis of (value, rate) for an innovation y of three axes with measurement
// noise sigma; P is inflated first when y is beyond `gate` standard deviations.
struct Gain {
  double value = 0, rate = 0;
};
Gain Correct(PropFilter::Covariance& P, const glm::dvec3& y, double sigma, double gate) {
  const double r = sigma * sigma;
  const double d2 = glm::dot(y, y) / (3 * (P.vv + r));  // per axis, in predicted variances
  if (d2 > gate * gate) {
    const double f = d2 / (gate * gate);
    P.vv *= f, P.vr *= f, P.rr *= f;
  }
  const double s = P.vv + r;
  const Gain k{P.vv / s, P.vr / s};
  P = {P.vv - k.value * P.vv, P.vr - k.value * P.vr, P.rr - k.rate * P.vr};
  return k;
}

}  // namespace

PropFilter::Covariance PropFilter::Covariance::Predicted(double dt, double psd) const {
  return {vv + 2 * dt * vr + dt * dt * rr + psd * dt * dt * dt / 3,
          vr + dt * rr + psd * dt * dt / 2, rr + psd * dt};
}

PropFilter::PropFilter(const PropSettings& settings, double resting_height_m)
    : settings_(settings), resting_height_m_(resting_height_m) {}

PropPrediction PropFilter::Predict(StampNs stamp_ns) const {
  const double dt = double(stamp_ns - last_measured_ns_) * 1e-9;
  if (!state_.tracked || dt <= 0)
    return {state_.T_table_can, settings_.position_noise_m, settings_.rotation_noise_rad};
  const Covariance p = P_pos_.Predicted(dt, settings_.acceleration_psd);
  const Covariance r = P_rot_.Predicted(dt, settings_.angular_acceleration_psd);
  return {{state_.T_table_can.p + v_m_s_ * dt,
           glm::normalize(Exp(w_rad_s_ * dt) * state_.T_table_can.q)},
          std::sqrt(p.vv),
          std::sqrt(r.vv)};
}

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
  const double dt_m = double(stamp_ns - last_measured_ns_) * 1e-9;
  const bool restart = !state_.ever_seen || !state_.tracked || dt_m <= 0;
  const PropSettings& s = settings_;
  if (restart) {
    state_.T_table_can = *measured;
    v_m_s_ = w_rad_s_ = glm::dvec3(0);
    P_pos_ = {s.position_noise_m * s.position_noise_m, 0, s.start_speed_m_s * s.start_speed_m_s};
    P_rot_ = {s.rotation_noise_rad * s.rotation_noise_rad, 0,
              s.start_turn_rad_s * s.start_turn_rad_s};
  } else {
    // Predict to this exposure, then correct with the measurement.
    const PropPrediction ahead = Predict(stamp_ns);
    P_pos_ = P_pos_.Predicted(dt_m, s.acceleration_psd);
    P_rot_ = P_rot_.Predicted(dt_m, s.angular_acceleration_psd);
    const glm::dvec3 y_p = measured->p - ahead.T_table_can.p;
    const Gain k_p = Correct(P_pos_, y_p, s.position_noise_m, s.innovation_gate);
    state_.T_table_can.p = ahead.T_table_can.p + k_p.value * y_p;
    v_m_s_ += k_p.rate * y_p;
    const glm::dvec3 y_r = RotationVector(measured->q * glm::conjugate(ahead.T_table_can.q));
    const Gain k_r = Correct(P_rot_, y_r, s.rotation_noise_rad, s.innovation_gate);
    state_.T_table_can.q = glm::normalize(Exp(k_r.value * y_r) * ahead.T_table_can.q);
    w_rad_s_ += k_r.rate * y_r;
  }
  last_measured_ns_ = stamp_ns;
  state_.v_m_s = v_m_s_;
  state_.w_rad_s = w_rad_s_;
  state_.ever_seen = true;
  state_.tracked = true;
  state_.unseen_s = 0;
  state_.held = state_.T_table_can.p.y > resting_height_m_ + settings_.held_above_m;
  return state_;
}

}  // namespace kobito::tracking
