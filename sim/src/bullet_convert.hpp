// Conversions between GLM/kobito types and Bullet's, at the module's edge.
#pragma once

#include <btBulletDynamicsCommon.h>

#include "kobito/config/types.hpp"

namespace kobito::sim {

inline btVector3 ToBt(const glm::dvec3& v) { return {btScalar(v.x), btScalar(v.y), btScalar(v.z)}; }
inline glm::dvec3 ToGlm(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
inline btQuaternion ToBt(const glm::dquat& q) {
  return {btScalar(q.x), btScalar(q.y), btScalar(q.z), btScalar(q.w)};
}
inline glm::dquat ToGlm(const btQuaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
inline btTransform ToBt(const Pose& p) { return btTransform(ToBt(p.q), ToBt(p.p)); }
inline Pose ToGlm(const btTransform& t) { return {ToGlm(t.getOrigin()), ToGlm(t.getRotation())}; }

}  // namespace kobito::sim
