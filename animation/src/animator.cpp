#include "kobito/animation/animator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kobito/config/reader.hpp"

namespace kobito::animation {
namespace {

bool Finite(const glm::dvec3& v) { return std::isfinite(v.x + v.y + v.z); }

// Evaluates set `i` of `a` at the phase `g` and the tilt of `k`.
void Evaluate(const CharacterAnimation& a, int i, const GaitPhase& g, const KPoint& tilt,
              Pose& out) {
  KPoint k = tilt;
  k[kX] = g.x;
  k[kZ] = g.z;
  EvaluateJob{.set = &a.sets[i], .at = k, .out = &out}.Run();
}

}  // namespace

int CharacterAnimation::FindSet(std::string_view name) const {
  auto it = std::ranges::find_if(sets, [&](const KeyframeSet& s) { return s.name() == name; });
  return it == sets.end() ? -1 : static_cast<int>(it - sets.begin());
}

Result<CharacterAnimation> LoadCharacterAnimation(const std::filesystem::path& data_dir,
                                                  std::string_view character) {
  return LoadCharacterAnimation(data_dir / "keyframes" / fmt::format("{}.toml", character));
}

Result<CharacterAnimation> LoadCharacterAnimation(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  CharacterAnimation anim;
  const std::filesystem::path space_file = file.parent_path() / root.String("space");
  anim.crossfade_s = root.Number("crossfade_s", Between(0.0, 10.0));
  const std::vector<std::string> set_files = root.StringList("sets");
  TableReader actions = root.Table("actions");
  if (!root.ok()) return std::unexpected(*doc->Finish());  // before reading the set files

  auto space = LoadKeyframeSpace(space_file);
  if (!space) return std::unexpected(space.error());
  anim.space = std::move(*space);
  auto model = LoadModel(anim.space.model_file);
  if (!model) return std::unexpected(model.error());
  anim.model = std::move(*model);
  for (const std::string& name : set_files) {
    auto set =
        LoadKeyframeSet(file.parent_path() / name, space_file, anim.space, anim.model.skeleton);
    if (!set) return std::unexpected(set.error());
    if (anim.FindSet(set->name()) >= 0)
      return Fail(root.Where("sets"), fmt::format("two sets are named '{}'", set->name()));
    anim.sets.push_back(std::move(*set));
  }

  auto set_index = [&](TableReader& t, std::string_view key) {
    const std::string name = t.String(key);
    const int i = anim.FindSet(name);
    if (t.ok() && i < 0) t.Error(key, fmt::format("no set is named '{}'", name));
    return i;
  };
  for (size_t a = 0; a < kActionCount; ++a) {
    if (!actions.Has(kActionNames[a])) {
      actions.Error({}, fmt::format("action '{}' is not mapped to a set", kActionNames[a]));
      break;
    }
    TableReader t = actions.Table(kActionNames[a]);
    if (t.Has("set")) {
      anim.actions[a].face_down = anim.actions[a].face_up = set_index(t, "set");
    } else {
      anim.actions[a].face_down = set_index(t, "face_down");
      anim.actions[a].face_up = set_index(t, "face_up");
    }
  }
  for (const std::string& key : actions.Keys())
    if (!ParseAction(key) && actions.ok())
      actions.Error(key, "unknown action (the actions are those of the state log)");
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return anim;
}

Animator::Animator(const CharacterAnimation& animation)
    : animation_(&animation),
      phases_(animation.sets.size()),
      set_(animation.actions[0].face_down),
      from_(RestPose(animation.model.skeleton)),
      to_(from_),
      current_(from_) {}

bool Animator::Update(const glm::dquat& q_table_body, const glm::dvec3& v_table_m_s,
                      const glm::dvec3& w_table_rad_s, double dt_s, Action action, Pose& out) {
  if (out.local_rotations.size() != current_.local_rotations.size() || !(dt_s > 0.0) ||
      !std::isfinite(dt_s) || !Finite(v_table_m_s) || !Finite(w_table_rad_s) ||
      !std::isfinite(glm::dot(q_table_body, q_table_body)) ||
      glm::dot(q_table_body, q_table_body) == 0.0)
    return false;
  const CharacterAnimation& a = *animation_;
  for (size_t i = 0; i < a.sets.size(); ++i)
    if (a.sets[i].stride_m() > 0.0)
      AdvanceGait(phases_[i], q_table_body, v_table_m_s, w_table_rad_s, dt_s, a.sets[i].stride_m(),
                  a.sets[i].turn_radius_m());
  const KPoint tilt = StateToK(GaitPhase{}, q_table_body);

  // A new action picks its set now; a continuing one keeps its set (stand-ups do not switch
  // sides when the pitch crosses zero on the way up).
  int wanted = set_;
  if (action != action_) {
    const ActionSets& rule = a.actions[static_cast<size_t>(action)];
    wanted = tilt[kThetaX] < 0.0 ? rule.face_up : rule.face_down;
  }
  if (!action_) {
    set_ = wanted;
  } else if (wanted != set_) {
    if (fading_) {
      from_ = current_;  // frozen: the blend so far
      from_set_ = -1;
    } else {
      from_set_ = set_;
    }
    set_ = wanted;
    fading_ = a.crossfade_s > 0.0;
    fade_elapsed_s_ = 0.0;
  }
  action_ = action;

  k_ = tilt;
  k_[kX] = phases_[set_].x;
  k_[kZ] = phases_[set_].z;
  if (fading_) {
    fade_elapsed_s_ += dt_s;
    if (from_set_ >= 0) Evaluate(a, from_set_, phases_[from_set_], tilt, from_);
    Evaluate(a, set_, phases_[set_], tilt, to_);
    // Done within rounding of crossfade_s, so a 0.2 s fade at 60 Hz takes 12 ticks.
    const double s = std::min(1.0, fade_elapsed_s_ / a.crossfade_s * (1.0 + 1e-9));
    BlendPoses(from_, to_, s * s * (3.0 - 2.0 * s), current_);
    fading_ = s < 1.0;
  } else {
    Evaluate(a, set_, phases_[set_], tilt, current_);
  }
  out.root_m = current_.root_m;
  std::ranges::copy(current_.local_rotations, out.local_rotations.begin());
  return true;
}

}  // namespace kobito::animation
