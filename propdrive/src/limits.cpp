#include "kobito/propdrive/limits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "common.hpp"

namespace kobito::propdrive {
namespace {

constexpr double kMaxStepS = 0.1;
using detail::ClampLength;

bool Finite(glm::dvec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Speed with which the setpoint may still head for a wall `d_m` away: braking at `a` per step of
// `dt` from it ends before the wall, and the next step's speed is again such a speed (so braking
// stays possible): the largest u with u^2 + 2 a u dt <= 2 a d.
double WallSpeed(double d_m, double a, double dt) {
  const double adt = a * dt;
  return std::max(0.0, -adt + std::sqrt(adt * adt + 2.0 * a * std::max(d_m, 0.0)));
}

// Braking on each axis by a * dt (never past rest).
double BrakeAxis(double v, double a, double dt) {
  const double slower = std::max(0.0, std::abs(v) - a * dt);
  return std::copysign(slower, v);
}

}  // namespace

glm::dvec2 Workspace::Clamp(glm::dvec2 p) const { return glm::clamp(p, min_xz_m, max_xz_m); }

bool Workspace::Contains(glm::dvec2 p) const {
  return p.x >= min_xz_m.x && p.x <= max_xz_m.x && p.y >= min_xz_m.y && p.y <= max_xz_m.y;
}

Result<Workspace> WorkspaceFromTable(const glm::dvec3& table_size_m, double margin_m) {
  const glm::dvec2 half{table_size_m.x / 2, table_size_m.z / 2};
  if (!(margin_m >= 0) || !(half.x > margin_m && half.y > margin_m))
    return Fail("prop drive workspace",
                fmt::format("a margin of {} m leaves nothing of a {} x {} m table top", margin_m,
                            table_size_m.x, table_size_m.z));
  return Workspace{.min_xz_m = -half + margin_m, .max_xz_m = half - margin_m};
}

SafetyLimiter::SafetyLimiter(const SafetyLimits& limits) : limits_(limits) {
  assert(limits.speed_m_s > 0 && std::isfinite(limits.speed_m_s));
  assert(limits.accel_m_s2 > 0 && std::isfinite(limits.accel_m_s2));
  const Workspace& w = limits.workspace;
  assert(Finite(w.min_xz_m) && Finite(w.max_xz_m) &&
         glm::all(glm::lessThan(w.min_xz_m, w.max_xz_m)));
  // Braking at a_w = a / sqrt(2) per axis, a setpoint at speed v towards an edge of reach_
  // stops within v^2 / (2 a_w) of it, and the device's extrapolation over H runs v H ahead of it:
  // s + v^2 / (2 a_w) >= v H for every v exactly when s >= a_w H^2 / 2.
  const double h = wire::kExtrapolateMs * 1e-3;
  const glm::dvec2 half = (w.max_xz_m - w.min_xz_m) / 2.0;
  const glm::dvec2 sliver =
      glm::min(glm::dvec2(limits.accel_m_s2 / std::sqrt(2.0) * h * h / 2), half);
  reach_ = {w.min_xz_m + sliver, w.max_xz_m - sliver};
  Reset((w.min_xz_m + w.max_xz_m) / 2.0);
  last_.flags = kLimitNoTarget;
}

void SafetyLimiter::Reset(glm::dvec2 p) {
  if (Finite(p)) last_.p_xz_m = reach_.Clamp(p);
  last_.v_xz_m_s = glm::dvec2(0.0);
  last_.magnet = false;
}

LimitedCommand SafetyLimiter::Step(const std::optional<CanTarget>& target, double dt) {
  dt = std::isfinite(dt) ? std::clamp(dt, 0.0, kMaxStepS) : 0.0;
  const Workspace& box = reach_;
  const double a = limits_.accel_m_s2, v_max = limits_.speed_m_s;
  // Each axis alone may use a / sqrt(2) to brake, so braking on both at once stays within a.
  const double a_axis = a / std::sqrt(2.0);
  const glm::dvec2 p = last_.p_xz_m, v = last_.v_xz_m_s;

  LimitedCommand out;
  std::optional<glm::dvec2> goal;
  double goal_speed = 0.0;
  if (!target) {
    out.flags = kLimitNoTarget;
  } else if (!Finite(target->p_xz_m) || std::isnan(target->speed_limit_m_s)) {
    out.flags = kLimitInvalid;
  } else if (!(target->tracking_age_s <= limits_.tracking_stale_s)) {
    out.flags = kLimitStale;
  } else {
    goal = box.Clamp(target->p_xz_m);
    if (*goal != target->p_xz_m) out.flags = kLimitClamped;
    goal_speed = std::clamp(target->speed_limit_m_s, 0.0, v_max);
    out.magnet = target->magnet;
  }
  if (dt == 0.0) {
    out.p_xz_m = p;
    out.v_xz_m_s = v;
    return last_ = out;
  }

  // The velocity wanted: towards the goal, slowing so as to stop on it, or rest.
  glm::dvec2 wanted(0.0);
  if (goal) {
    const glm::dvec2 e = *goal - p;
    const double d = glm::length(e);
    const double s = std::min({goal_speed, std::sqrt(2.0 * a_axis * d), d / dt});
    if (d > 0) wanted = e * (s / d);
  }
  // Velocities that can still stop before each wall.
  const glm::dvec2 up{WallSpeed(box.max_xz_m.x - p.x, a_axis, dt),
                      WallSpeed(box.max_xz_m.y - p.y, a_axis, dt)};
  const glm::dvec2 down{WallSpeed(p.x - box.min_xz_m.x, a_axis, dt),
                        WallSpeed(p.y - box.min_xz_m.y, a_axis, dt)};
  auto feasible = [&](glm::dvec2 u) { return ClampLength(glm::clamp(u, -down, up), v_max); };
  // `brake` satisfies every limit (the previous step left a state from which braking each axis
  // at a_axis stays clear of the walls); `reach` all but the acceleration. The set of allowed
  // velocities is convex, so the furthest point towards `reach` on the segment from `brake` that
  // keeps the acceleration limit is allowed too. (feasible() on `brake` only absorbs rounding.)
  const glm::dvec2 brake = feasible({BrakeAxis(v.x, a_axis, dt), BrakeAxis(v.y, a_axis, dt)});
  const glm::dvec2 reach = feasible(v + ClampLength(wanted - v, a * dt));
  const glm::dvec2 d0 = brake - v, e = reach - brake;
  const double r = a * dt;
  double s = 1.0;
  const double qa = glm::dot(e, e);
  if (qa > 0 && glm::length(d0 + e) > r) {
    const double qb = 2.0 * glm::dot(d0, e), qc = glm::dot(d0, d0) - r * r;
    s = std::clamp((-qb + std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa), 0.0,
                   1.0);
  }
  out.v_xz_m_s = brake + s * e;
  out.p_xz_m = box.Clamp(p + out.v_xz_m_s * dt);
  return last_ = out;
}

SafetyLimits MakeSafetyLimits(const PropDriveSettings& s, const Workspace& workspace) {
  return {.workspace = workspace,
          .speed_m_s = s.speed_m_s,
          .accel_m_s2 = s.accel_m_s2,
          .tracking_stale_s = s.tracking_stale_s};
}

}  // namespace kobito::propdrive
