#include "kobito/runtime/kobito_poses.hpp"

#include <cassert>

namespace kobito::runtime {

KobitoPoses::KobitoPoses(const animation::CharacterAnimation& animation) : animation_(&animation) {}

void KobitoPoses::Update(const sim::World& world) {
  while (int(animators_.size()) < world.kobito_count()) {
    animators_.emplace_back(*animation_);
    poses_.push_back(animation::RestPose(animation_->model.skeleton));
  }
  const double dt_s = world.def().tick_s();
  for (int i = 0; i < world.kobito_count(); ++i) {
    const sim::KobitoView& k = world.kobito(i);
    // The world resets a body that blew up, so its state is finite; every action has a set.
    const bool updated = animators_[size_t(i)].Update(k.T_table_body.q, k.v_m_s, k.w_rad_s, dt_s,
                                                      k.ai.action, poses_[size_t(i)]);
    assert(updated);
    (void)updated;
  }
}

}  // namespace kobito::runtime
