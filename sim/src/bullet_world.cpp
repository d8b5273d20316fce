#include "bullet_world.hpp"

#include "bullet_convert.hpp"

namespace kobito::sim {

BulletWorld::BulletWorld(const WorldDef& def, const glm::dvec3& gravity_m_s2) {
  world.setGravity(ToBt(gravity_m_s2));
  btContactSolverInfo& info = world.getSolverInfo();
  info.m_numIterations = def.solver_iterations;
  info.m_splitImpulse = true;
  info.m_splitImpulsePenetrationThreshold = btScalar(-def.split_impulse_threshold_m);

  table_shape = std::make_unique<btBoxShape>(ToBt(def.table_size_m * 0.5));
  table_shape->setMargin(btScalar(def.table.collision_margin_m));  // inside the box: true size
  table_shape->initializePolyhedralFeatures();
  btRigidBody::btRigidBodyConstructionInfo table_info(0, nullptr, table_shape.get());
  table_info.m_startWorldTransform.setOrigin(btVector3(0, btScalar(-def.table_size_m.y / 2), 0));
  table_info.m_friction = btScalar(def.table.friction);
  table_info.m_restitution = btScalar(def.table.restitution);
  table = std::make_unique<btRigidBody>(table_info);
  world.addRigidBody(table.get());
}

BulletWorld::~BulletWorld() { world.removeRigidBody(table.get()); }

}  // namespace kobito::sim
