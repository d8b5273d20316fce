// The character AI of shared/METHOD.md ("Character AI"): posture-control states with their
// forces (eq. 3-6), movement control (eq. 7-8, Table 2) and the behaviour that picks the action.
// Pure functions of the body state and the character's constants: no Bullet, no clock.
// The posture state machine (our design of the paper's missing Fig. 9) is drawn in
// docs/character-ai.md; its thresholds live in config/default/kobito.toml.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string_view>

#include "kobito/config/action.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"

namespace kobito::sim {

enum class Posture { kNormal, kBalance, kSettle, kStandup };

// Names as the state log writes them: "normal", "balance", ... (the actions' names:
// ActionName, kobito/config/action.hpp).
std::string_view Name(Posture p);

// A character's rigid-body state in the table frame.
struct BodyState {
  glm::dvec3 p_m{0.0};       // body-frame origin (on the ground between the feet)
  glm::dquat q{1, 0, 0, 0};  // T_table_body rotation
  glm::dvec3 v_m_s{0.0};     // velocity of the centre of mass
  glm::dvec3 w_rad_s{0.0};   // angular velocity
};

// What the character knows of its surroundings, once per tick.
struct Perception {
  bool has_target = false;            // a can exists
  glm::dvec3 target_m{0.0};           // the nearest can's centre
  bool touching_can = false;          // its can-contact shape touches a can
  bool on_table = false;              // its floor-contact shape touches the table
  glm::dvec2 table_half_size_m{0.0};  // the table top spans [-x, x] by [-z, z]
};

// The AI's memory between ticks.
struct AiState {
  Posture posture = Posture::kNormal;
  Action action = Action::kIdle;
  double posture_time_s = 0.0;  // time in the current posture
  double rest_time_s = 0.0;     // time at rest while settling
};

// Force through, and torque about, the centre of mass, in the table frame.
struct Wrench {
  glm::dvec3 force_n{0.0};
  glm::dvec3 torque_nm{0.0};
};

// Once per tick of length dt_s: posture transitions, then (in the normal posture) the action.
void Decide(const CharacterDef& def, Behaviour behaviour, const BodyState& body,
            const Perception& seen, double dt_s, AiState& ai);

// Every physics step: posture force and torque of the current posture, plus, in the normal
// posture, the movement force and torque of the current action, each applied at its point
// (the feet, or a quarter of the height below the top while pushing). The settle damping acts
// only on the table: a Kobito in the air falls freely.
Wrench Control(const CharacterDef& def, const BodyState& body, const Perception& seen,
               const AiState& ai);

}  // namespace kobito::sim
