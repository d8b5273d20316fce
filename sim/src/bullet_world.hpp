// The Bullet dynamics world every simulation here runs in: solver settings for objects a few
// centimetres tall and the static table top, both from a WorldDef. Shared by World and the
// ragdoll baseline, so the two are compared on the same world.
#pragma once

#include <btBulletDynamicsCommon.h>

#include <memory>

#include "kobito/config/world_def.hpp"

namespace kobito::sim {

struct BulletWorld {
  // `gravity_m_s2`: the world's gravity, table frame (the character's, CharacterDef).
  BulletWorld(const WorldDef& def, const glm::dvec3& gravity_m_s2);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  // Exactly one physics step of dt_s (Bullet's variable-step mode: no accumulator, no
  // interpolation, so the step count never depends on floating-point time sums).
  void Step(double dt_s) { world.stepSimulation(btScalar(dt_s), 0); }

  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btRigidBody> table;
};

}  // namespace kobito::sim
