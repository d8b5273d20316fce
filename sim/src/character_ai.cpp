#include "kobito/sim/character_ai.hpp"

#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "kobito/config/tilt.hpp"

namespace kobito::sim {
namespace {

double WrapPi(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a;
}

// x if |x| < limit / gain, else saturated to |limit| along x (eq. 7-8).
glm::dvec3 Saturate(double gain, const glm::dvec3& error, double limit) {
  glm::dvec3 out = gain * error;
  double n = glm::length(out);
  return n >= limit ? error * (limit / glm::length(error)) : out;
}

const ActionGains& GainsOf(const CharacterDef& def, Action a) {
  switch (a) {
    case Action::kTurnLeft:
      return def.turn_left;
    case Action::kTurnRight:
      return def.turn_right;
    case Action::kRun:
      return def.run;
    case Action::kPush:
      return def.push;
    default:
      return def.walk;
  }
}

void Enter(AiState& ai, Posture p) {
  ai.posture = p;
  ai.posture_time_s = 0.0;
  ai.rest_time_s = 0.0;
}

void UpdatePosture(const PostureTransitions& t, const BodyState& body, double dt_s, AiState& ai) {
  const Tilt tilt = TiltOf(body.q);
  const double pitch = std::abs(tilt.pitch_rad), roll = std::abs(tilt.roll_rad);
  const glm::dvec3 w_body = glm::conjugate(body.q) * body.w_rad_s;
  const double rate = glm::length(body.w_rad_s), speed = glm::length(body.v_m_s);
  const bool fallen = pitch > t.fall_pitch || roll > t.fall_roll;
  ai.posture_time_s += dt_s;
  switch (ai.posture) {
    case Posture::kNormal:
      if (fallen)
        Enter(ai, Posture::kSettle);
      else if (pitch > t.balance_enter_pitch)
        Enter(ai, Posture::kBalance);
      break;
    case Posture::kBalance:
      if (fallen || ai.posture_time_s > t.balance_timeout_s || speed > t.balance_fall_speed_m_s)
        Enter(ai, Posture::kSettle);
      else if (pitch < t.balance_exit_pitch && std::abs(w_body.x) < t.balance_exit_rate_rad_s &&
               speed < t.balance_exit_speed_m_s)
        Enter(ai, Posture::kNormal);
      break;
    case Posture::kSettle:
      ai.rest_time_s =
          (speed < t.rest_speed_m_s && rate < t.rest_rate_rad_s) ? ai.rest_time_s + dt_s : 0.0;
      // At rest lying on its front or back, or leaning on a side facet of its floor shape (a body
      // of this size rests stably at about 40 degrees of roll there): stand up.
      if (ai.rest_time_s >= t.rest_time_s &&
          ((roll < t.lying_roll_max && pitch > t.lying_pitch_min && pitch < t.lying_pitch_max) ||
           (pitch < t.lying_pitch_min && roll < t.leaning_roll_max)))
        Enter(ai, Posture::kStandup);
      break;
    case Posture::kStandup:
      if (pitch < t.standup_done_pitch && roll < t.standup_done_roll &&
          rate < t.standup_done_rate_rad_s)
        Enter(ai, Posture::kNormal);
      else if (roll > t.leaning_roll_max || ai.posture_time_s > t.standup_timeout_s)
        Enter(ai, Posture::kSettle);
      break;
  }
}

bool InsideSafeArea(const BehaviourDef& b, const Perception& seen, const glm::dvec3& p) {
  return std::abs(p.x) <= seen.table_half_size_m.x - b.edge_margin_m &&
         std::abs(p.z) <= seen.table_half_size_m.y - b.edge_margin_m;
}

Action ChooseAction(const CharacterDef& def, const BodyState& body, const Perception& seen,
                    Action previous) {
  const BehaviourDef& b = def.behaviour;
  const double yaw = TiltOf(body.q).yaw_rad;
  const glm::dvec3 forward(std::sin(yaw), 0.0, std::cos(yaw));  // Roty(yaw) * +z
  const glm::dvec3 feet(body.p_m.x, 0.0, body.p_m.z);
  // Heading for the can unless that leads off the table; then for the table's centre.
  const bool edge_ahead = !InsideSafeArea(b, seen, feet + forward * b.edge_lookahead_m);
  const glm::dvec3 goal =
      edge_ahead ? glm::dvec3(0.0) : glm::dvec3(seen.target_m.x, 0.0, seen.target_m.z);
  const glm::dvec3 to_goal = goal - feet;
  const double distance = glm::length(to_goal);
  const double error = distance > 1e-9 ? WrapPi(std::atan2(to_goal.x, to_goal.z) - yaw) : 0.0;

  if (!edge_ahead && seen.touching_can && std::abs(error) < b.push_max_heading)
    return Action::kPush;
  const bool turning = previous == Action::kTurnLeft || previous == Action::kTurnRight;
  if (std::abs(error) > (turning ? b.turn_exit : b.turn_enter))
    return error > 0.0 ? Action::kTurnLeft : Action::kTurnRight;  // +yaw turns towards +x, the left
  const bool running = previous == Action::kRun;
  return distance > (running ? b.run_exit_m : b.run_enter_m) ? Action::kRun : Action::kWalk;
}

}  // namespace

std::string_view Name(Posture p) {
  switch (p) {
    case Posture::kNormal:
      return "normal";
    case Posture::kBalance:
      return "balance";
    case Posture::kSettle:
      return "settle";
    case Posture::kStandup:
      return "standup";
  }
  return "?";
}

void Decide(const CharacterDef& def, Behaviour behaviour, const BodyState& body,
            const Perception& seen, double dt_s, AiState& ai) {
  UpdatePosture(def.transitions, body, dt_s, ai);
  if (ai.posture == Posture::kStandup)
    ai.action = Action::kStandup;
  else if (ai.posture != Posture::kNormal || behaviour != Behaviour::kSeekCan || !seen.has_target)
    ai.action = Action::kIdle;
  else
    ai.action = ChooseAction(def, body, seen, ai.action);
}

Wrench Control(const CharacterDef& def, const BodyState& body, const Perception& seen,
               const AiState& ai) {
  const glm::dmat3 R = glm::mat3_cast(body.q);
  const glm::dvec3 ex = R[0], ey = R[1], ez = R[2];
  const Tilt tilt = TiltOf(body.q);
  const double pitch = tilt.pitch_rad, roll = tilt.roll_rad;
  const glm::dvec3 v_body = glm::transpose(R) * body.v_m_s;
  const glm::dvec3 w_body = glm::transpose(R) * body.w_rad_s;
  const PostureGains& g = def.posture;
  const glm::dvec3 feet = R * (-def.com_m);  // from the centre of mass, table axes
  Wrench out;
  auto apply_at = [&](const glm::dvec3& force, const glm::dvec3& lever) {
    out.force_n += force;
    out.torque_nm += glm::cross(lever, force);
  };
  switch (ai.posture) {
    case Posture::kNormal:  // eq. (3)
      out.torque_nm += -g.normal_pitch_stiffness_nm_per_rad * pitch * ex;
      break;
    case Posture::kBalance:  // eq. (4), at the lowest point: the feet
      apply_at((g.balance_pitch_gain_n_per_rad * pitch +
                g.balance_velocity_sign * g.balance_velocity_gain_n_s_per_m * v_body.z +
                g.balance_rate_gain_n_s_per_rad * w_body.x) *
                   ez,
               feet);
      break;
    case Posture::kSettle:  // eq. (5), lying on the table
      if (seen.on_table) out.force_n += -g.settle_damping_n_s_per_m * body.v_m_s;
      break;
    case Posture::kStandup:  // eq. (6)
      out.torque_nm += -g.standup_stiffness_nm_per_rad * (pitch * ex + roll * ez) -
                       g.standup_damping_nm_s_per_rad * body.w_rad_s;
      break;
  }
  if (ai.posture == Posture::kNormal && ai.action != Action::kIdle) {  // eq. (7)-(8)
    const ActionGains& a = GainsOf(def, ai.action);
    glm::dvec3 lever = feet;
    if (ai.action == Action::kPush)
      lever =
          R * (glm::dvec3(0.0, (1.0 - def.push_point_from_top) * def.height_m, 0.0) - def.com_m);
    const glm::dvec3 dv = a.v0_m_s * ez - body.v_m_s, dw = a.w0_rad_s * ey - body.w_rad_s;
    if (glm::length(dv) > 0.0) apply_at(Saturate(def.kpf_n_s_per_m, dv, a.f0_n), lever);
    if (glm::length(dw) > 0.0) out.torque_nm += Saturate(def.kpn_nm_s_per_rad, dw, a.n0_nm);
  }
  return out;
}

}  // namespace kobito::sim
