#include "kobito/runtime/sim_stats.hpp"

#include <cmath>
#include <numbers>

#include "kobito/config/tilt.hpp"

namespace kobito::runtime {
namespace {
double PlaneDistance(const glm::dvec3& a, const glm::dvec3& b) {
  return std::hypot(a.x - b.x, a.z - b.z);
}
}  // namespace

void SimStats::Observe(const sim::World& world) {
  constexpr double kToDeg = 180.0 / std::numbers::pi;
  kobitos_.resize(size_t(world.kobito_count()));
  for (int i = 0; i < world.kobito_count(); ++i) {
    const sim::KobitoView& k = world.kobito(i);
    KobitoStats& s = kobitos_[size_t(i)];
    const Tilt tilt = TiltOf(k.T_table_body.q);
    s.max_abs_pitch_deg = std::max(s.max_abs_pitch_deg, std::abs(tilt.pitch_rad) * kToDeg);
    s.max_abs_roll_deg = std::max(s.max_abs_roll_deg, std::abs(tilt.roll_rad) * kToDeg);
    if (size_t(i) < last_.size()) {
      const sim::KobitoView& before = last_[size_t(i)];
      s.distance_m += PlaneDistance(k.T_table_body.p, before.T_table_body.p);
      const sim::Posture from = before.ai.posture, to = k.ai.posture;
      if (from != to && to == sim::Posture::kSettle) ++s.falls;
      if (from == sim::Posture::kStandup && to == sim::Posture::kNormal) ++s.standups;
      if (before.ai.action != Action::kPush && k.ai.action == Action::kPush) ++s.pushes;
    }
  }
  last_.clear();
  for (int i = 0; i < world.kobito_count(); ++i) last_.push_back(world.kobito(i));
  if (world.can_count() > 0) {
    const glm::dvec3 p = world.can(0).T_table_can.p;
    if (has_last_can_) can_travel_m_ += PlaneDistance(p, last_can_);
    last_can_ = p;
    has_last_can_ = true;
  }
}

}  // namespace kobito::runtime
