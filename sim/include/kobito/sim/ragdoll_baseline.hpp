// The benchmark's baseline, not part of the installation: characters as a typical physics
// ragdoll (11 capsule bodies, 10 motorised joints holding a standing pose, as PuppetMaster-style
// systems drive them), Kobito-sized, in the same Bullet world (table, solver, steps) as World.
#pragma once

#include <glm/vec3.hpp>
#include <memory>

#include "kobito/config/world_def.hpp"

namespace kobito::sim {

class RagdollBaseline {
 public:
  // `count` ragdolls standing on a grid `spacing_m` apart under `gravity_m_s2` (the Kobitos'
  // world's, CharacterDef::gravity_m_s2); the table is sized to fit.
  RagdollBaseline(WorldDef def, const glm::dvec3& gravity_m_s2, int count, double spacing_m);
  ~RagdollBaseline();
  // One tick: WorldDef::substeps physics steps, motor targets refreshed every step.
  void Tick();
  int body_count() const;
  int joint_count() const;
  // Height of ragdoll i's head above the table, metres (a standing ragdoll keeps it up).
  double head_height_m(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::sim
