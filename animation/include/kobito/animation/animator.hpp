// A character's animation: its model, keyframe sets and the action -> set map (immutable,
// loaded once), and the Animator, the per-character state the simulation steps every tick.
//
// Wiring (one Animator per character, stepped once per sim tick after the physics step):
//   auto anim = LoadCharacterAnimation(kobito::DefaultDataDir(), "kobito");  // Result<...>
//   Animator animator(*anim);
//   Pose pose = RestPose(anim->model.skeleton);             // caller-owned, reused
//   animator.Update(q_table_body, v_table_m_s, w_table_rad_s, dt_s, Action::kWalk, pose);
//   log: animator.set_name(), animator.k()  (k = [x, z, theta_x, theta_z], radians)
#pragma once

#include <array>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/animation/keyframe_set.hpp"
#include "kobito/animation/model.hpp"
#include "kobito/animation/state_map.hpp"
#include "kobito/config/action.hpp"
#include "kobito/config/error.hpp"

namespace kobito::animation {

// Which set an action shows. Most actions name one set; one that depends on how the body lies
// (standup) names a set for face down (theta_x >= 0) and one for face up (theta_x < 0). The
// choice is made when the action starts and held while it lasts.
struct ActionSets {
  int face_down = -1;  // index into CharacterAnimation::sets
  int face_up = -1;
};

struct CharacterAnimation {
  KeyframeSpace space;
  Model model;
  std::vector<KeyframeSet> sets;
  std::array<ActionSets, kActionCount> actions;  // by Action
  double crossfade_s = 0.0;  // time to fade from the old set's pose to the new one's

  // Index into sets, or -1.
  int FindSet(std::string_view name) const;
};

// Loads a character's animation file (keyframes/<character>.toml of a data folder): its space,
// model and keyframe sets. Every action (kActionNames) must be mapped. Errors name the file,
// line and field.
Result<CharacterAnimation> LoadCharacterAnimation(const std::filesystem::path& file);
// The same for <data_dir>/keyframes/<character>.toml.
Result<CharacterAnimation> LoadCharacterAnimation(const std::filesystem::path& data_dir,
                                                  std::string_view character);

// Per-character animation state: the gait phase of every set (F), the current set and the
// cross-fade. Deterministic: the same inputs give bit-identical poses. Update does not allocate.
class Animator {
 public:
  // Keeps a reference to `animation`, which must outlive the Animator. Starts in the set of
  // "idle" at phase 0, not fading.
  explicit Animator(const CharacterAnimation& animation);

  // One tick: advances every set's gait phase by the body's motion (q_table_body, the body's
  // orientation; v_table_m_s and w_table_rad_s, its velocity and angular velocity in the table
  // frame; dt_s > 0 seconds), picks the set
  // for `action`, cross-fades on a change of set (smoothstep weight over
  // crossfade_s; a change during a fade starts from the current blended pose) and writes the
  // pose, in the body frame, into `out` (made with RestPose of the model's skeleton).
  // Returns false and changes nothing for a non-finite input, dt_s <= 0 or a pose of another
  // skeleton.
  bool Update(const glm::dquat& q_table_body, const glm::dvec3& v_table_m_s,
              const glm::dvec3& w_table_rad_s, double dt_s, Action action, Pose& out);

  // The current set's name and the point of K it was evaluated at (its own gait phase).
  const std::string& set_name() const { return animation_->sets[set_].name(); }
  const KPoint& k() const { return k_; }
  bool fading() const { return fading_; }

 private:
  const CharacterAnimation* animation_;
  std::vector<GaitPhase> phases_;  // per set
  std::optional<Action> action_;   // unset before the first Update
  int set_ = 0;
  int from_set_ = -1;  // while fading: the old set, still playing; -1: from_ is frozen
  bool fading_ = false;
  double fade_elapsed_s_ = 0.0;
  KPoint k_{};
  Pose from_, to_, current_;
};

}  // namespace kobito::animation
