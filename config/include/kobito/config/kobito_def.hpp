// A character's rigid body, collision shapes, controller and AI constants
// (config/default/kobito.toml). The file writes the dynamic constants in the paper's model units
// ([units]); LoadCharacterDef converts them, and everything here is SI. Body frame y up, z
// forward, x left, origin at the feet.
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito {

// Partner classes a collision shape can touch.
enum class Partner : unsigned { kTable = 1u, kCan = 2u, kKobito = 4u };

struct ConvexShapeDef {
  std::vector<glm::dvec3> points_m;  // hull vertices, body frame; validated convex, non-empty
  unsigned collides_with = 0;        // bit set of Partner

  bool operator==(const ConvexShapeDef&) const = default;
};

// One row of the paper's Table 2 (plus run): targets and saturation limits of eq. (7)-(8).
struct ActionGains {
  double v0_m_s = 0.0;
  double w0_rad_s = 0.0;
  double f0_n = 0.0;
  double n0_nm = 0.0;

  bool operator==(const ActionGains&) const = default;
};

struct PostureGains {
  double normal_pitch_stiffness_nm_per_rad = 0.0;  // eq. (3)
  double balance_pitch_gain_n_per_rad = 0.0;       // eq. (4)
  double balance_velocity_gain_n_s_per_m = 0.0;    // >= 0; its sign in eq. (4) is the next
  double balance_velocity_sign = 0;                // +1 or -1: the lost operator of eq. (4)
  double balance_rate_gain_n_s_per_rad = 0.0;
  double settle_damping_n_s_per_m = 0.0;      // eq. (5)
  double standup_stiffness_nm_per_rad = 0.0;  // eq. (6)
  double standup_damping_nm_s_per_rad = 0.0;

  bool operator==(const PostureGains&) const = default;
};

// Thresholds of the posture state machine (docs/character-ai.md); angles in radians.
struct PostureTransitions {
  double balance_enter_pitch = 0.0;
  double balance_exit_pitch = 0.0;
  double balance_exit_rate_rad_s = 0.0;
  double balance_exit_speed_m_s = 0.0;
  double fall_pitch = 0.0;
  double fall_roll = 0.0;
  double balance_timeout_s = 0.0;
  double balance_fall_speed_m_s = 0.0;
  double rest_speed_m_s = 0.0;
  double rest_rate_rad_s = 0.0;
  double rest_time_s = 0.0;
  double lying_roll_max = 0.0;
  double lying_pitch_min = 0.0;
  double lying_pitch_max = 0.0;
  double leaning_roll_max = 0.0;
  double standup_done_pitch = 0.0;
  double standup_done_roll = 0.0;
  double standup_done_rate_rad_s = 0.0;
  double standup_timeout_s = 0.0;

  bool operator==(const PostureTransitions&) const = default;
};

struct BehaviourDef {
  double turn_enter = 0.0;  // radians
  double turn_exit = 0.0;
  double run_enter_m = 0.0;
  double run_exit_m = 0.0;
  double push_max_heading = 0.0;
  double touch_distance_m = 0.0;
  double edge_margin_m = 0.0;
  double edge_lookahead_m = 0.0;

  bool operator==(const BehaviourDef&) const = default;
};

// The paper's model units (kobito.toml [units]): what one unit of length, time and mass is in
// SI, and the gravity the constants were made for, in model units.
struct ModelUnits {
  double length_m = 0;
  double time_s = 0;
  double mass_kg = 0;
  double gravity = 0;  // model length / model time^2

  double force_n() const { return mass_kg * length_m / (time_s * time_s); }
  double torque_nm() const { return force_n() * length_m; }
  double speed_m_s() const { return length_m / time_s; }
  double gravity_m_s2() const { return gravity * length_m / (time_s * time_s); }

  bool operator==(const ModelUnits&) const = default;
};

struct CharacterDef {
  std::string name;
  ModelUnits units;
  glm::dvec3 gravity_m_s2{0.0};  // the world the character was made for falls so (-y)
  double mass_kg = 0.0;
  glm::dvec3 inertia_kg_m2{0.0};  // principal moments about the body axes at the centre of mass
  glm::dvec3 com_m{0.0};
  double height_m = 0.0;
  double friction_standing = 0.0;  // against the table when not moving itself
  double friction_moving = 0.0;    // while walking, running, turning or pushing
  double restitution = 0.0;
  double collision_margin_m = 0.0;
  ConvexShapeDef floor_contact;
  ConvexShapeDef can_contact;
  double kpf_n_s_per_m = 0.0;
  double kpn_nm_s_per_rad = 0.0;
  double push_point_from_top = 0;
  ActionGains walk, run, turn_left, turn_right, push;
  PostureGains posture;
  PostureTransitions transitions;
  BehaviourDef behaviour;

  bool operator==(const CharacterDef&) const = default;
};

// The embedded default: kobito.toml of DefaultDataDir().
std::filesystem::path DefaultCharacterFile();

// Reads `file` over DefaultCharacterFile() (a field the file leaves out is the default file's);
// errors name file:line and field (unknown fields are errors).
Result<CharacterDef> LoadCharacterDef(const std::filesystem::path& file);

// Checks that `points` are the vertices of a convex polyhedron with volume: at least 4 points,
// not all in a plane, and none inside the hull of the others (a shape written as a non-convex
// outline). The error names the offending point's index.
std::optional<std::string> CheckConvexHull(const std::vector<glm::dvec3>& points);

}  // namespace kobito
