#include "kobito/sim/ragdoll_baseline.hpp"

#include <cmath>
#include <vector>

#include "bullet_convert.hpp"
#include "bullet_world.hpp"

namespace kobito::sim {
namespace {

// Body parts of an 8.5 cm ragdoll, standing: capsule radius, cylinder height (vertical), centre.
struct Part {
  float radius_m, height_m;
  btVector3 centre_m;
  float mass_kg;
};
// pelvis, torso, head, 2 upper arms, 2 forearms, 2 thighs, 2 shins: 40 g in all.
const Part kParts[] = {
    {0.009f, 0.004f, {0.0f, 0.034f, 0.0f}, 0.008f},
    {0.009f, 0.010f, {0.0f, 0.052f, 0.0f}, 0.010f},
    {0.010f, 0.0f, {0.0f, 0.075f, 0.0f}, 0.006f},
    {0.004f, 0.008f, {0.015f, 0.056f, 0.0f}, 0.002f},
    {0.004f, 0.008f, {-0.015f, 0.056f, 0.0f}, 0.002f},
    {0.0035f, 0.008f, {0.015f, 0.040f, 0.0f}, 0.0015f},
    {0.0035f, 0.008f, {-0.015f, 0.040f, 0.0f}, 0.0015f},
    {0.005f, 0.006f, {0.006f, 0.019f, 0.0f}, 0.003f},
    {0.005f, 0.006f, {-0.006f, 0.019f, 0.0f}, 0.003f},
    {0.0045f, 0.003f, {0.006f, 0.0055f, 0.0f}, 0.0015f},
    {0.0045f, 0.003f, {-0.006f, 0.0055f, 0.0f}, 0.0015f},
};
// Joints: parent, child, pivot (table frame of the standing pose), hinge (else cone-twist).
struct Joint {
  int parent, child;
  btVector3 pivot_m;
  bool hinge;
};
const Joint kJoints[] = {
    {0, 1, {0.0f, 0.042f, 0.0f}, false},   {1, 2, {0.0f, 0.065f, 0.0f}, false},
    {1, 3, {0.011f, 0.060f, 0.0f}, false}, {1, 4, {-0.011f, 0.060f, 0.0f}, false},
    {3, 5, {0.015f, 0.048f, 0.0f}, true},  {4, 6, {-0.015f, 0.048f, 0.0f}, true},
    {0, 7, {0.006f, 0.028f, 0.0f}, false}, {0, 8, {-0.006f, 0.028f, 0.0f}, false},
    {7, 9, {0.006f, 0.011f, 0.0f}, true},  {8, 10, {-0.006f, 0.011f, 0.0f}, true},
};
constexpr float kMotorImpulse = 2e-5f;  // N m s per step, per joint
// PuppetMaster's "pin": every body is pulled towards its place in the animated pose by a damped
// spring (natural frequency 20 rad/s, critically damped), which keeps the ragdoll standing.
constexpr double kPinOmega = 20.0;

}  // namespace

struct RagdollBaseline::Impl {
  WorldDef def;
  BulletWorld bullet;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // one per part, shared by all ragdolls
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<btVector3> targets;  // each body's place in the standing pose
  std::vector<std::unique_ptr<btTypedConstraint>> joints;
  Impl(const WorldDef& d, const glm::dvec3& g) : def(d), bullet(d, g) {}
  ~Impl() {
    for (auto& j : joints) bullet.world.removeConstraint(j.get());
    for (auto& b : bodies) bullet.world.removeRigidBody(b.get());
  }
};

static WorldDef Sized(WorldDef def, int count, double spacing_m) {
  const int side = int(std::ceil(std::sqrt(double(count))));
  def.table_size_m.x = def.table_size_m.z = side * spacing_m + 0.3;
  return def;
}

RagdollBaseline::RagdollBaseline(WorldDef def, const glm::dvec3& gravity_m_s2, int count,
                                 double spacing_m)
    : impl_(std::make_unique<Impl>(Sized(def, count, spacing_m), gravity_m_s2)) {
  Impl& w = *impl_;
  for (const Part& p : kParts) {
    btCollisionShape* s =
        p.height_m > 0 ? static_cast<btCollisionShape*>(new btCapsuleShape(p.radius_m, p.height_m))
                       : new btSphereShape(p.radius_m);
    s->setMargin(btScalar(w.def.table.collision_margin_m));
    w.shapes.emplace_back(s);
  }
  const int side = int(std::ceil(std::sqrt(double(count))));
  const double extent = side * spacing_m;
  for (int r = 0; r < count; ++r) {
    const btVector3 origin(btScalar((r % side + 0.5) * spacing_m - extent / 2), 0,
                           btScalar((r / side + 0.5) * spacing_m - extent / 2));
    const size_t first = w.bodies.size();
    for (size_t i = 0; i < std::size(kParts); ++i) {
      btVector3 inertia;
      w.shapes[i]->calculateLocalInertia(kParts[i].mass_kg, inertia);
      btRigidBody::btRigidBodyConstructionInfo info(kParts[i].mass_kg, nullptr, w.shapes[i].get(),
                                                    inertia);
      info.m_startWorldTransform.setOrigin(origin + kParts[i].centre_m);
      info.m_friction = btScalar(1.0);
      auto body = std::make_unique<btRigidBody>(info);
      body->setActivationState(DISABLE_DEACTIVATION);
      w.bullet.world.addRigidBody(body.get());
      w.bodies.push_back(std::move(body));
      w.targets.push_back(origin + kParts[i].centre_m);
    }
    for (const Joint& j : kJoints) {
      btRigidBody& a = *w.bodies[first + size_t(j.parent)];
      btRigidBody& b = *w.bodies[first + size_t(j.child)];
      const btVector3 pivot = origin + j.pivot_m;
      btTransform fa(btQuaternion::getIdentity(), pivot - a.getWorldTransform().getOrigin());
      btTransform fb(btQuaternion::getIdentity(), pivot - b.getWorldTransform().getOrigin());
      if (j.hinge) {
        auto h = std::make_unique<btHingeConstraint>(a, b, fa, fb);
        h->setLimit(-2.0f, 0.0f);
        h->enableAngularMotor(true, 0.0f, kMotorImpulse);
        w.joints.push_back(std::move(h));
      } else {
        auto c = std::make_unique<btConeTwistConstraint>(a, b, fa, fb);
        c->setLimit(0.8f, 0.8f, 0.5f);
        c->enableMotor(true);
        c->setMaxMotorImpulse(kMotorImpulse);
        w.joints.push_back(std::move(c));
      }
      w.bullet.world.addConstraint(w.joints.back().get(), true);
    }
  }
}

RagdollBaseline::~RagdollBaseline() = default;

void RagdollBaseline::Tick() {
  Impl& w = *impl_;
  for (int step = 0; step < w.def.substeps; ++step) {
    // The animation's target pose, refreshed every step as a PuppetMaster-style driver does.
    for (auto& j : w.joints)
      if (j->getConstraintType() == CONETWIST_CONSTRAINT_TYPE)
        static_cast<btConeTwistConstraint*>(j.get())->setMotorTarget(btQuaternion::getIdentity());
    for (size_t i = 0; i < w.bodies.size(); ++i) {
      btRigidBody& b = *w.bodies[i];
      const btScalar m = btScalar(1.0) / b.getInvMass();
      b.applyCentralForce(m * btScalar(kPinOmega * kPinOmega) *
                              (w.targets[i] - b.getWorldTransform().getOrigin()) -
                          m * btScalar(2.0 * kPinOmega) * b.getLinearVelocity());
    }
    w.bullet.Step(w.def.substep_s());
  }
}

int RagdollBaseline::body_count() const { return int(impl_->bodies.size()); }
int RagdollBaseline::joint_count() const { return int(impl_->joints.size()); }
double RagdollBaseline::head_height_m(int i) const {
  return impl_->bodies.at(size_t(i) * std::size(kParts) + 2)->getWorldTransform().getOrigin().y();
}

}  // namespace kobito::sim
