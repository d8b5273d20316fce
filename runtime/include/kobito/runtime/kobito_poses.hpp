// The animation side of every Kobito in a world: one Animator per Kobito, stepped after each
// simulation tick with its body's state and its AI's action (shared/METHOD.md, Fig. 1 steps 3-4).
#pragma once

#include <vector>

#include "kobito/animation/animator.hpp"
#include "kobito/sim/world.hpp"

namespace kobito::runtime {

class KobitoPoses {
 public:
  // Keeps a reference to `animation`, which must outlive this.
  explicit KobitoPoses(const animation::CharacterAnimation& animation);

  // After each World::Tick: adds animators for new Kobitos, then advances every one by a tick.
  void Update(const sim::World& world);

  const animation::Animator& animator(int id) const { return animators_.at(size_t(id)); }
  const animation::Pose& pose(int id) const { return poses_.at(size_t(id)); }  // body frame

 private:
  const animation::CharacterAnimation* animation_;
  std::vector<animation::Animator> animators_;
  std::vector<animation::Pose> poses_;
};

}  // namespace kobito::runtime
