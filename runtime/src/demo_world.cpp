#include "kobito/runtime/demo_world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace kobito::runtime {
namespace {

glm::dvec2 Xz(const glm::dvec3& p) { return {p.x, p.z}; }

}  // namespace

DemoWorld::DemoWorld(const VisitorDef& def, const DemoGeometry& geometry)
    : def_(def),
      geometry_(geometry),
      rng_(def.seed),
      can_{{def.can_start_m.x, geometry.can_size_m / 2, def.can_start_m.y}, {1, 0, 0, 0}},
      next_visit_s_(def.first_visit_s) {}

void DemoWorld::SetPointer(const std::optional<glm::dvec3>& held_at_table) {
  pointer_ = held_at_table;
}

CanHolder DemoWorld::holder() const {
  if (dragged_) return CanHolder::kPointer;
  return phase_ == VisitorPhase::kAway ? CanHolder::kTable : CanHolder::kVisitor;
}

void DemoWorld::MovedOnTable(const Pose& T_table_can) {
  if (holder() == CanHolder::kTable) can_ = T_table_can;
}

double DemoWorld::Uniform(double lo, double hi) {
  return lo + (hi - lo) * double(rng_() >> 11) * 0x1.0p-53;
}

glm::dvec2 DemoWorld::CentreOf(const Pose& T_table_kobito) const {
  // The body's middle, not its feet: a Kobito lying down reaches half its height from there.
  return Xz(T_table_kobito * glm::dvec3(0, geometry_.kobito_height_m / 2, 0));
}

bool DemoWorld::Upright(const Pose& T_table_kobito) const {
  const glm::dvec3 up = T_table_kobito.q * glm::dvec3(0, 1, 0);
  return up.y >= std::cos(glm::radians(def_.upright_deg));
}

bool DemoWorld::InArea(glm::dvec2 p) const {
  return def_.area_min_m.x <= p.x && p.x <= def_.area_max_m.x && def_.area_min_m.y <= p.y &&
         p.y <= def_.area_max_m.y;
}

bool DemoWorld::OnTable(glm::dvec2 p) const {
  return std::abs(p.x) <= geometry_.table_size_m.x / 2 &&
         std::abs(p.y) <= geometry_.table_size_m.y / 2;
}

double DemoWorld::Clearance(glm::dvec2 p, std::span<const Pose> kobitos, int except) const {
  double nearest = INFINITY;
  for (size_t k = 0; k < kobitos.size(); ++k)
    if (int(k) != except) nearest = std::min(nearest, glm::distance(p, CentreOf(kobitos[k])));
  return nearest;
}

void DemoWorld::Rest(double next_visit_s) {
  phase_ = VisitorPhase::kAway;
  target_ = -1;
  can_.p.y = geometry_.can_size_m / 2;
  next_visit_s_ = next_visit_s;
}

// Kobitos are visited in rounds, each round in a fresh random order; one lying down or outside
// the area when its turn comes is left for the next round.
bool DemoWorld::StartVisit(std::span<const Pose> kobitos) {
  if (round_next_ >= round_.size()) {
    round_.resize(kobitos.size());
    for (size_t i = 0; i < round_.size(); ++i) round_[i] = int(i);
    for (size_t i = round_.size(); i > 1; --i) std::swap(round_[i - 1], round_[rng_() % i]);
    round_next_ = 0;
  }
  while (round_next_ < round_.size()) {
    const int k = round_[round_next_++];
    if (size_t(k) < kobitos.size() && Upright(kobitos[size_t(k)]) &&
        InArea(CentreOf(kobitos[size_t(k)]))) {
      target_ = k;
      return true;
    }
  }
  return false;
}

// One of the evenly spaced headings (turned by a random offset per visit) whose start is in the
// area and clear of the other Kobitos, at random; failing that, the one starting nearest the
// area's centre.
glm::dvec2 DemoWorld::ChooseDirection(std::span<const Pose> kobitos) {
  const glm::dvec2 centre = CentreOf(kobitos[size_t(target_)]);
  const double step = 2 * std::numbers::pi / def_.poke_directions;
  const double offset = Uniform(0, step);
  std::array<glm::dvec2, kMaxPokeDirections> fit{};
  int fits = 0;
  glm::dvec2 fallback{0, 1};
  double fallback_distance = INFINITY;
  const glm::dvec2 area_centre = (def_.area_min_m + def_.area_max_m) / 2.0;
  for (int i = 0; i < def_.poke_directions; ++i) {
    const double a = offset + step * i;
    const glm::dvec2 dir{std::sin(a), std::cos(a)};
    const glm::dvec2 start = centre + dir * def_.poke_start_m;
    if (InArea(start) && Clearance(start, kobitos, target_) >= def_.clearance_m &&
        OnTable(centre - dir * def_.push_room_m))
      fit[fits++] = dir;
    if (glm::distance(start, area_centre) < fallback_distance)
      fallback_distance = glm::distance(start, area_centre), fallback = dir;
  }
  return fits > 0 ? fit[size_t(rng_() % std::uint64_t(fits))] : fallback;
}

// The candidate spot farthest from every Kobito.
glm::dvec2 DemoWorld::ChooseSpot(std::span<const Pose> kobitos) {
  glm::dvec2 best{0.0};
  double best_clearance = -1;
  for (int i = 0; i < def_.put_down_candidates; ++i) {
    const glm::dvec2 p{Uniform(def_.area_min_m.x, def_.area_max_m.x),
                       Uniform(def_.area_min_m.y, def_.area_max_m.y)};
    const double c = Clearance(p, kobitos, -1);
    if (c > best_clearance) best_clearance = c, best = p;
  }
  return best;
}

bool DemoWorld::MoveTo(const glm::dvec3& target, double speed_m_s) {
  const glm::dvec3 d = target - can_.p;
  const double step = speed_m_s * dt_s_, left = glm::length(d);
  if (left <= step) {
    can_.p = target;
    return true;
  }
  can_.p += d * (step / left);
  return false;
}

const Pose& DemoWorld::Update(double t_s, std::span<const Pose> kobitos) {
  dt_s_ = std::max(0.0, t_s - t_s_);
  t_s_ = t_s;
  const double rest_y = geometry_.can_size_m / 2;

  if (pointer_) {
    dragged_ = true;
    phase_ = VisitorPhase::kAway;
    target_ = -1;
    const glm::dvec2 half = geometry_.table_size_m / 2.0 - geometry_.can_size_m / 2;
    MoveTo({std::clamp(pointer_->x, -half.x, half.x), rest_y + def_.drag_lift_m,
            std::clamp(pointer_->z, -half.y, half.y)},
           def_.drag_speed_m_s);
    return can_;
  }
  if (dragged_) {  // let go: the can rests where the pointer left it
    dragged_ = false;
    Rest(t_s + Uniform(def_.rest_s.x, def_.rest_s.y));
    return can_;
  }

  // The chosen Kobito, if it is still there (the caller's Kobito count is fixed in practice).
  const Pose* target =
      target_ >= 0 && size_t(target_) < kobitos.size() ? &kobitos[size_t(target_)] : nullptr;
  auto give_up = [&] { phase_ = VisitorPhase::kRaise; };
  switch (phase_) {
    case VisitorPhase::kAway:
      if (t_s < next_visit_s_) break;
      if (StartVisit(kobitos))
        phase_ = VisitorPhase::kPickUp;
      else
        Rest(t_s + Uniform(def_.rest_s.x, def_.rest_s.y));
      break;
    case VisitorPhase::kPickUp:
      if (MoveTo({can_.p.x, def_.carry_height_m, can_.p.z}, def_.lift_speed_m_s)) {
        if (!target) {
          give_up();
          break;
        }
        direction_ = ChooseDirection(kobitos);
        phase_ = VisitorPhase::kCarry;
      }
      break;
    case VisitorPhase::kCarry:
    case VisitorPhase::kLower: {
      // Beside the Kobito, following it as it walks.
      if (!target || !Upright(*target)) {
        give_up();
        break;
      }
      const glm::dvec2 start = CentreOf(*target) + direction_ * def_.poke_start_m;
      const bool carry = phase_ == VisitorPhase::kCarry;
      if (MoveTo({start.x, carry ? def_.carry_height_m : def_.poke_height_m, start.y},
                 carry ? def_.carry_speed_m_s : def_.lift_speed_m_s)) {
        phase_ = carry ? VisitorPhase::kLower : VisitorPhase::kSwing;
        // The swing aims where the Kobito is when it starts, as a hand would.
        const glm::dvec2 end = CentreOf(*target) + direction_ * def_.poke_reach_m;
        hit_m_ = {end.x, def_.poke_height_m, end.y};
      }
      break;
    }
    case VisitorPhase::kSwing:
      if (MoveTo(hit_m_, def_.poke_speed_m_s)) {
        phase_ = VisitorPhase::kHold;
        phase_start_s_ = t_s;
      }
      break;
    case VisitorPhase::kHold:
      if (t_s - phase_start_s_ >= def_.poke_hold_s) phase_ = VisitorPhase::kRetract;
      break;
    case VisitorPhase::kRetract: {
      const glm::dvec2 back = Xz(hit_m_) + direction_ * (def_.poke_start_m - def_.poke_reach_m);
      if (MoveTo({back.x, def_.poke_height_m, back.y}, def_.retract_speed_m_s))
        phase_ = VisitorPhase::kRaise;
      break;
    }
    case VisitorPhase::kRaise:
      if (MoveTo({can_.p.x, def_.carry_height_m, can_.p.z}, def_.lift_speed_m_s)) {
        spot_m_ = ChooseSpot(kobitos);
        phase_ = VisitorPhase::kCarryToSpot;
      }
      break;
    case VisitorPhase::kCarryToSpot:
      if (MoveTo({spot_m_.x, def_.carry_height_m, spot_m_.y}, def_.carry_speed_m_s))
        phase_ = VisitorPhase::kPutDown;
      break;
    case VisitorPhase::kPutDown:
      // Never onto a Kobito: a kinematic can lowered onto one would launch it.
      if (Clearance(spot_m_, kobitos, -1) < def_.clearance_m) {
        phase_ = VisitorPhase::kRaise;
        break;
      }
      if (MoveTo({spot_m_.x, rest_y, spot_m_.y}, def_.lift_speed_m_s))
        Rest(t_s + Uniform(def_.rest_s.x, def_.rest_s.y));
      break;
  }
  return can_;
}

}  // namespace kobito::runtime
