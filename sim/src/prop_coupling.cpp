#include "kobito/sim/prop_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

namespace kobito::sim {
namespace {

bool Finite(const glm::dvec3& v) { return std::isfinite(v.x + v.y + v.z); }
bool Finite(const glm::dquat& q) { return std::isfinite(q.w + q.x + q.y + q.z); }

// The rotation about y only.
glm::dquat Yaw(double rad) { return {std::cos(rad / 2), 0.0, std::sin(rad / 2), 0.0}; }

// Of the cube's six face normals, the one closest to the table's up, in the table frame.
glm::dvec3 UpmostFace(const glm::dquat& q) {
  glm::dvec3 best{0.0};
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 n{0.0};
    n[axis] = 1.0;
    n = q * n;
    if (n.y < 0) n = -n;
    if (n.y > best.y) best = n;
  }
  return best;
}

}  // namespace

std::string_view Name(DriveState s) { return s == DriveState::kDriving ? "driving" : "yielded"; }

PropCoupling::PropCoupling(const WorldDef& world, double gravity_m_s2, const Pose& T_table_can,
                           const DriveReach& reach)
    : def_(world.coupling),
      half_edge_m_(world.can_size_m / 2),
      table_half_m_(world.table_size_m.x / 2, world.table_size_m.z / 2),
      reach_(reach),
      mass_kg_(world.coupling.apparent_mass_kg),
      // A solid cube about its vertical axis: m a^2 / 6.
      inertia_kg_m2_(mass_kg_ * world.can_size_m * world.can_size_m / 6),
      weight_n_(world.can_mass_kg * gravity_m_s2),
      // A tin stands on the rim of its square bottom (edge a): the friction torque of a spin about
      // the centre is the force times the rim's mean distance from it, a (sqrt 2 + asinh 1) / 4.
      friction_radius_m_(world.can_size_m * (std::numbers::sqrt2 + std::asinh(1.0)) / 4),
      max_speed_m_s_(world.max_speed_m_s),
      history_(std::size_t(std::ceil((def_.follow_lag_s + def_.stale_s) * world.tick_hz)) + 2) {
  Snap(T_table_can);
}

void PropCoupling::Snap(const Pose& T_table_can) {
  // Level the orientation by the smallest turn that brings the upmost face's normal to y.
  const glm::dvec3 up = UpmostFace(T_table_can.q);
  const glm::dvec3 axis = glm::cross(up, glm::dvec3(0, 1, 0));
  const double s = glm::length(axis);
  glm::dquat level{1, 0, 0, 0};
  if (s > 1e-12) level = glm::angleAxis(std::atan2(s, up.y), axis / s);
  q_base_ = glm::normalize(level * T_table_can.q);
  p_m_ = {T_table_can.p.x, T_table_can.p.z};
  yaw_rad_ = 0.0;
  view_.v_m_s = {0.0, 0.0};
  view_.yaw_rate_rad_s = 0.0;
  UpdatePose();
}

void PropCoupling::UpdatePose() {
  view_.T_table_can = {{p_m_.x, half_edge_m_, p_m_.y}, Yaw(yaw_rad_) * q_base_};
}

void PropCoupling::Yield() {
  if (view_.state == DriveState::kDriving) ++view_.yields;
  view_.state = DriveState::kYielded;
  view_.v_m_s = {0.0, 0.0};
  view_.yaw_rate_rad_s = 0.0;
  departed_since_s_ = resting_since_s_ = -1.0;
}

bool PropCoupling::Usable(const TrackedCan& seen) const {
  const Pose& T = seen.T_table_can;
  if (!Finite(T.p) || !Finite(T.q) || !Finite(seen.v_m_s) || !std::isfinite(seen.t_s)) return false;
  const double q_norm = glm::length(T.q);
  return std::abs(q_norm - 1.0) < 1e-3 && std::abs(T.p.x) < table_half_m_.x &&
         std::abs(T.p.z) < table_half_m_.y;
}

bool PropCoupling::Lifted(const TrackedCan& seen) const {
  const double level = UpmostFace(seen.T_table_can.q).y;
  return seen.held || seen.T_table_can.p.y - half_edge_m_ > def_.lift_m ||
         level < std::cos(def_.tilt_deg * std::numbers::pi / 180);
}

glm::dvec2 PropCoupling::CommandedAt(double t_s) const {
  // The ring holds ticks in time order from the oldest; between entries the motion is linear.
  const std::size_t cap = history_.size(), first = (history_next_ + cap - history_size_) % cap;
  const Commanded* prev = nullptr;
  for (std::size_t i = 0; i < history_size_; ++i) {
    const Commanded& c = history_[(first + i) % cap];
    if (c.t_s >= t_s) {
      if (!prev) return c.p_m;
      const double f = (t_s - prev->t_s) / (c.t_s - prev->t_s);
      return glm::mix(prev->p_m, c.p_m, f);
    }
    prev = &c;
  }
  return prev ? prev->p_m : p_m_;
}

void PropCoupling::Observe(const TrackedCan& seen) {
  if (!Usable(seen)) {  // a NaN or a pose off the table is no measurement: the drive must not act
    ++view_.rejected;
    Yield();
    return;
  }
  if (seen_any_ && seen.t_s < last_frame_t_s_) {  // out of order: older than what it decided on
    ++view_.rejected;
    return;
  }
  seen_any_ = true;
  last_frame_t_s_ = seen.t_s;
  const bool lost_or_lifted = !seen.tracked || Lifted(seen);
  if (view_.state == DriveState::kDriving) {
    view_.departure_m = glm::length(glm::dvec2(seen.T_table_can.p.x, seen.T_table_can.p.z) -
                                    CommandedAt(seen.t_s - def_.follow_lag_s));
    // The following error grows with speed (the loop's lag is not one number: the filter's falls
    // as the can speeds up, the stage's rises with its acceleration); the tracked can's speed,
    // not the virtual one's, so a can a hand stops soon gets the bare depart_m.
    const double tolerance_m =
        def_.depart_m + def_.depart_lag_s * glm::length(glm::dvec2(seen.v_m_s.x, seen.v_m_s.z));
    if (lost_or_lifted) {
      Yield();
    } else if (view_.departure_m <= tolerance_m) {
      departed_since_s_ = -1.0;
    } else {
      if (departed_since_s_ < 0) departed_since_s_ = seen.t_s;
      if (seen.t_s - departed_since_s_ >= def_.depart_s) Yield();
    }
  }
  if (view_.state == DriveState::kDriving) return;
  // Yielded: the tracked pose rules; a can that rests on the table long enough is driven again.
  view_.departure_m = 0.0;
  if (!lost_or_lifted) Snap(seen.T_table_can);
  const bool resting = !lost_or_lifted && glm::length(seen.v_m_s) < def_.rest_speed_m_s;
  if (!resting) {
    resting_since_s_ = -1.0;
    return;
  }
  if (resting_since_s_ < 0) resting_since_s_ = seen.t_s;
  if (seen.t_s - resting_since_s_ >= def_.resume_s) {
    view_.state = DriveState::kDriving;
    resting_since_s_ = -1.0;
    history_size_ = 0;  // what was commanded before the yield is no reference for the real can
  }
}

void PropCoupling::Step(const glm::dvec2& impulse_n_s, double angular_impulse_n_m_s, double dt_s) {
  if (!std::isfinite(impulse_n_s.x + impulse_n_s.y + angular_impulse_n_m_s)) {
    ++view_.rejected;
    return;
  }
  tick_impulse_n_s_ += impulse_n_s;
  tick_s_ += dt_s;
  if (view_.state != DriveState::kDriving) return;
  // Semi-implicit Coulomb friction on the twist (v, w) after the contact impulse, with an
  // elliptic limit surface (Goyal et al.): the can stays put while the impulse it would take to
  // stop it lies inside the friction limits of this step; otherwise friction acts against the
  // twist with its full strength and stops each component rather than reversing it.
  const glm::dvec2 v0 = view_.v_m_s;
  const double w0 = view_.yaw_rate_rad_s;
  const glm::dvec2 v_free = v0 + impulse_n_s / mass_kg_;
  const double w_free = w0 + angular_impulse_n_m_s / inertia_kg_m2_;
  const bool at_rest = v0 == glm::dvec2(0.0) && w0 == 0.0;
  const double mu = at_rest ? def_.static_friction : def_.sliding_friction;
  const double f_max = mu * weight_n_ * dt_s, t_max = f_max * friction_radius_m_;
  const double fx = mass_kg_ * v_free.x / f_max, fz = mass_kg_ * v_free.y / f_max;
  const double ft = inertia_kg_m2_ * w_free / t_max;
  if (fx * fx + fz * fz + ft * ft <= 1.0) {
    view_.v_m_s = {0.0, 0.0};
    view_.yaw_rate_rad_s = 0.0;
    return;
  }
  const double r = friction_radius_m_;
  const double twist = std::sqrt(glm::dot(v_free, v_free) + r * r * w_free * w_free);
  glm::dvec2 v = v_free - (f_max / mass_kg_) * v_free / twist;
  double w = w_free - (t_max / inertia_kg_m2_) * (r * w_free) / twist;
  if (glm::dot(v, v_free) < 0) v = {0.0, 0.0};
  if (w * w_free < 0) w = 0.0;
  if (glm::length(v) > max_speed_m_s_ || !std::isfinite(v.x + v.y + w)) {
    ++view_.rejected;  // a blow-up in the contacts: back to the tracked can
    Yield();
    return;
  }
  // The drive's workspace stops the can like a wall (inelastic): pushed on past it, the virtual
  // can would run away from a real can the stage cannot take there. A can put down outside it
  // stays where it is rather than jump in.
  const glm::dvec2 from = p_m_;
  p_m_ += v * dt_s;
  for (int axis = 0; axis < 2; ++axis) {
    const double lo = std::min(reach_.min_xz_m[axis], from[axis]);
    const double hi = std::max(reach_.max_xz_m[axis], from[axis]);
    if (p_m_[axis] >= lo && p_m_[axis] <= hi) continue;
    p_m_[axis] = std::clamp(p_m_[axis], lo, hi);
    v[axis] = 0.0;
  }
  view_.v_m_s = v;
  view_.yaw_rate_rad_s = w;
  yaw_rad_ += w * dt_s;
  UpdatePose();
}

void PropCoupling::EndTick(double t_s) {
  view_.push_n = tick_s_ > 0 ? tick_impulse_n_s_ / tick_s_ : glm::dvec2(0.0);
  tick_impulse_n_s_ = {0.0, 0.0};
  tick_s_ = 0.0;
  if (view_.state == DriveState::kDriving && (!seen_any_ || t_s - last_frame_t_s_ > def_.stale_s))
    Yield();
  history_[history_next_] = {t_s, p_m_};
  history_next_ = (history_next_ + 1) % history_.size();
  history_size_ = std::min(history_size_ + 1, history_.size());
}

}  // namespace kobito::sim
