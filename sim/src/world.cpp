#include "kobito/sim/world.hpp"

#include <BulletCollision/CollisionDispatch/btCompoundCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCompoundCompoundCollisionAlgorithm.h>
#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>

#include "bullet_convert.hpp"
#include "bullet_world.hpp"

namespace kobito::sim {
namespace {

// Each collision shape carries its partner class (bits 0-7) and the classes it meets (bits 8-15)
// in its user index; Bullet asks before colliding two child shapes of compounds.
int ShapeTag(Partner self, unsigned meets) { return int(unsigned(self) | (meets << 8)); }

bool PartnersMeet(const btCollisionShape* a, const btCollisionShape* b) {
  const int ta = a->getUserIndex(), tb = b->getUserIndex();
  if (ta < 0 || tb < 0) return true;  // an untagged shape (a compound itself) defers to children
  const unsigned ca = ta & 0xff, ma = (ta >> 8) & 0xff, cb = tb & 0xff, mb = (tb >> 8) & 0xff;
  return (ma & cb) && (mb & ca);
}

constexpr unsigned kAll =
    unsigned(Partner::kTable) | unsigned(Partner::kCan) | unsigned(Partner::kKobito);
enum class Kind { kTable, kCan, kKobito };

// A convex hull with polyhedral features: Bullet clips contact patches against the authored
// faces (resting and sliding contacts get all their points at once, at the true surface); the
// collision margin only pads the distance queries.
Result<std::unique_ptr<btConvexHullShape>> Hull(const std::vector<glm::dvec3>& points,
                                                double margin) {
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& p : points) hull->addPoint(ToBt(p), false);
  hull->recalcLocalAabb();
  hull->setMargin(btScalar(margin));
  if (!hull->initializePolyhedralFeatures())
    return Fail("", "Bullet could not build the hull's faces");
  return hull;
}

struct KobitoBody {
  std::unique_ptr<btRigidBody> body;
  Pose spawn;
  Behaviour behaviour;
  KobitoView view;
  bool on_table = false;  // from the last tick's contacts
  Perception seen = {};   // this tick's, for the control laws
  struct ActivePush {
    KobitoPush push;
    double left_s;  // time still to push; < 0 once given
  };
  std::vector<ActivePush> pushes;  // experiments only: empty in the installation
};

struct CanBody {
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  Pose spawn;
  Pose from, to;  // kinematic: this tick's motion
  CanView view;
  std::optional<PropCoupling> drive;
  btVector3 step_impulse{0, 0, 0}, step_moment{0, 0, 0};  // from the Kobitos, one physics step
};

}  // namespace

struct World::Impl {
  WorldDef def;
  CharacterDef character;
  std::unique_ptr<BulletWorld> bullet;
  btDiscreteDynamicsWorld& world;
  btCollisionDispatcher& dispatcher;

  std::unique_ptr<btBoxShape> can_shape;
  std::unique_ptr<btConvexHullShape> floor_hull, can_hull;
  std::unique_ptr<btCompoundShape> kobito_shape;
  btVector3 kobito_inertia;
  std::vector<KobitoBody> kobitos;
  std::vector<CanBody> cans;
  std::int64_t ticks = 0;
  ResetCounts resets;
  bool any_drive = false;

  ~Impl() {
    for (auto& k : kobitos) world.removeRigidBody(k.body.get());
    for (auto& c : cans) world.removeRigidBody(c.body.get());
  }

  Impl(const WorldDef& d, const CharacterDef& c)
      : def(d),
        character(c),
        bullet(std::make_unique<BulletWorld>(d, c.gravity_m_s2)),
        world(bullet->world),
        dispatcher(bullet->dispatcher) {}

  btTransform ComOf(const Pose& T_table_body) const {
    return ToBt(T_table_body) * btTransform(btQuaternion::getIdentity(), ToBt(character.com_m));
  }

  BodyState StateOf(const btRigidBody& b) const {
    Pose com = ToGlm(b.getWorldTransform());
    return {.p_m = com * (-character.com_m),
            .q = com.q,
            .v_m_s = ToGlm(b.getLinearVelocity()),
            .w_rad_s = ToGlm(b.getAngularVelocity())};
  }

  bool Runaway(const btRigidBody& b) const {
    const btVector3 v = b.getLinearVelocity(), w = b.getAngularVelocity();
    const btVector3 p = b.getWorldTransform().getOrigin();
    const bool finite =
        std::isfinite(p.x() + p.y() + p.z() + v.x() + v.y() + v.z() + w.x() + w.y() + w.z());
    return !finite || v.length() > def.max_speed_m_s || w.length() > def.max_angular_speed_rad_s ||
           p.y() < def.fallen_below_m;
  }

  static void Place(btRigidBody& b, const btTransform& t) {
    b.setWorldTransform(t);
    b.setInterpolationWorldTransform(t);
    b.setLinearVelocity(btVector3(0, 0, 0));
    b.setAngularVelocity(btVector3(0, 0, 0));
    b.clearForces();
    if (b.getMotionState()) b.getMotionState()->setWorldTransform(t);
  }

  Perception PerceptionOf(const KobitoBody& k) const {
    Perception seen{.table_half_size_m = {def.table_size_m.x / 2, def.table_size_m.z / 2}};
    double best = INFINITY;
    for (const auto& c : cans) {
      glm::dvec3 d = c.view.T_table_can.p - k.view.T_table_body.p;
      double dist = std::hypot(d.x, d.z);
      if (dist < best) best = dist, seen.has_target = true, seen.target_m = c.view.T_table_can.p;
    }
    seen.touching_can = k.view.touching_can;
    seen.on_table = k.on_table;
    return seen;
  }

  // Which Kobitos touch a can (through their can-contact shape) or the table (floor contact).
  void UpdateContacts() {
    for (auto& k : kobitos) k.view.touching_can = k.on_table = false;
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      const btCollisionObject* a = m->getBody0();
      const btCollisionObject* b = m->getBody1();
      if (a->getUserIndex2() != int(Kind::kKobito)) std::swap(a, b);
      if (a->getUserIndex2() != int(Kind::kKobito) || b->getUserIndex2() == int(Kind::kKobito))
        continue;
      bool touching = false;
      for (int p = 0; p < m->getNumContacts(); ++p)
        touching |= m->getContactPoint(p).getDistance() < character.behaviour.touch_distance_m;
      if (!touching) continue;
      KobitoBody& k = kobitos[size_t(a->getUserIndex())];
      if (b->getUserIndex2() == int(Kind::kCan))
        k.view.touching_can = true;
      else
        k.on_table = true;
    }
  }

  // After a physics step: the impulses of that step the Kobitos put on each driven can, summed
  // over the contact points (normal and friction), with their moment about the can's centre.
  // Impulse on body A is +n j + d1 j1 + d2 j2 (n: the normal on B), on body B the opposite.
  void PushDrives(double dt_s) {
    for (auto& c : cans) c.step_impulse = c.step_moment = btVector3(0, 0, 0);
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      const btCollisionObject* a = m->getBody0();
      const btCollisionObject* b = m->getBody1();
      const bool can_is_a = a->getUserIndex2() == int(Kind::kCan);
      const btCollisionObject* can = can_is_a ? a : b;
      const btCollisionObject* other = can_is_a ? b : a;
      if (can->getUserIndex2() != int(Kind::kCan) || other->getUserIndex2() != int(Kind::kKobito))
        continue;
      CanBody& c = cans[size_t(can->getUserIndex())];
      if (!c.drive) continue;
      const btVector3 centre = c.body->getWorldTransform().getOrigin();
      const btScalar sign = can_is_a ? 1 : -1;
      for (int p = 0; p < m->getNumContacts(); ++p) {
        const btManifoldPoint& pt = m->getContactPoint(p);
        const btVector3 j = sign * (pt.m_normalWorldOnB * pt.getAppliedImpulse() +
                                    pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                    pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2);
        const btVector3& at = can_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
        c.step_impulse += j;
        c.step_moment += (at - centre).cross(j);
      }
    }
    for (auto& c : cans)
      if (c.drive) c.drive->Step({c.step_impulse.x(), c.step_impulse.z()}, c.step_moment.y(), dt_s);
  }

  // This physics step's share of each of k's pushes, through its point.
  void ApplyPushes(KobitoBody& k, double dt_s) {
    const btVector3 lever = k.body->getWorldTransform().getBasis() *
                            ToBt(glm::dvec3(0.0) - character.com_m);  // com -> body origin
    for (auto& a : k.pushes) {
      if (a.left_s < 0) continue;
      const btVector3 rel = lever + k.body->getWorldTransform().getBasis() * ToBt(a.push.at_body_m);
      if (a.push.duration_s <= 0) {
        k.body->applyImpulse(ToBt(a.push.impulse_n_s), rel);
        a.left_s = -1;
        continue;
      }
      const double share = std::min(dt_s, a.left_s) / a.push.duration_s;
      k.body->applyForce(ToBt(a.push.impulse_n_s * (share / dt_s)), rel);
      a.left_s -= dt_s;
      if (a.left_s <= 1e-12) a.left_s = -1;
    }
    std::erase_if(k.pushes, [](const KobitoBody::ActivePush& a) { return a.left_s < 0; });
  }

  void UpdateViews() {
    for (auto& k : kobitos) {
      BodyState s = StateOf(*k.body);
      k.view.T_table_body = {s.p_m, s.q};
      k.view.v_m_s = s.v_m_s;
      k.view.w_rad_s = s.w_rad_s;
    }
    for (auto& c : cans) {
      c.view.T_table_can = ToGlm(c.body->getWorldTransform());
      c.view.v_m_s = ToGlm(c.body->getLinearVelocity());
      c.view.w_rad_s = ToGlm(c.body->getAngularVelocity());
    }
  }

  void ResetRunaways() {
    for (auto& k : kobitos) {
      if (!Runaway(*k.body)) continue;
      Place(*k.body, ComOf(k.spawn));
      k.view.ai = AiState{};
      ++resets.kobitos;
    }
    for (auto& c : cans) {
      if (c.view.mode != CanMode::kDynamic || !Runaway(*c.body)) continue;
      Place(*c.body, ToBt(c.spawn));
      ++resets.cans;
    }
  }
};

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

Result<World> World::Create(const WorldDef& def, const CharacterDef& character) {
  gCompoundChildShapePairCallback = PartnersMeet;
  gCompoundCompoundChildShapePairCallback = PartnersMeet;
  auto impl = std::make_unique<Impl>(def, character);
  Impl& w = *impl;
  w.bullet->table_shape->setUserIndex(ShapeTag(Partner::kTable, kAll));
  w.bullet->table->setUserIndex2(int(Kind::kTable));

  const double half = def.can_size_m / 2;
  w.can_shape =
      std::make_unique<btBoxShape>(btVector3(btScalar(half), btScalar(half), btScalar(half)));
  w.can_shape->setMargin(btScalar(def.can.collision_margin_m));
  w.can_shape->setUserIndex(ShapeTag(Partner::kCan, kAll));
  w.can_shape->initializePolyhedralFeatures();

  auto floor = Hull(character.floor_contact.points_m, character.collision_margin_m);
  if (!floor) return Fail("shape.floor_contact", floor.error().what);
  auto can = Hull(character.can_contact.points_m, character.collision_margin_m);
  if (!can) return Fail("shape.can_contact", can.error().what);
  w.floor_hull = std::move(*floor);
  w.can_hull = std::move(*can);
  w.floor_hull->setUserIndex(ShapeTag(Partner::kKobito, character.floor_contact.collides_with));
  w.can_hull->setUserIndex(ShapeTag(Partner::kKobito, character.can_contact.collides_with));
  // The rigid body's frame is its centre of mass: the shapes sit at -com in it.
  w.kobito_shape = std::make_unique<btCompoundShape>(false, 2);
  const btTransform shift(btQuaternion::getIdentity(), ToBt(-character.com_m));
  w.kobito_shape->addChildShape(shift, w.floor_hull.get());
  w.kobito_shape->addChildShape(shift, w.can_hull.get());
  w.kobito_inertia = ToBt(character.inertia_kg_m2);
  return World(std::move(impl));
}

int World::AddKobito(const Pose& T_table_body, Behaviour behaviour) {
  Impl& w = *impl_;
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(w.character.mass_kg), nullptr,
                                                w.kobito_shape.get(), w.kobito_inertia);
  info.m_startWorldTransform = w.ComOf(T_table_body);
  info.m_friction = btScalar(w.character.friction_standing);
  info.m_restitution = btScalar(w.character.restitution);
  KobitoBody k{.body = std::make_unique<btRigidBody>(info),
               .spawn = T_table_body,
               .behaviour = behaviour,
               .view = {},
               .pushes = {}};
  const int id = int(w.kobitos.size());
  k.body->setActivationState(DISABLE_DEACTIVATION);  // the AI pushes it every step
  k.body->setUserIndex(id);
  k.body->setUserIndex2(int(Kind::kKobito));
  w.world.addRigidBody(k.body.get());
  w.kobitos.push_back(std::move(k));
  w.kobitos.back().view.T_table_body = T_table_body;
  return id;
}

int World::AddCan(const Pose& T_table_can, CanMode mode) {
  Impl& w = *impl_;
  const bool dynamic = mode == CanMode::kDynamic;
  const double mass = dynamic ? w.def.can_mass_kg : 0.0;
  btVector3 inertia(0, 0, 0);
  if (dynamic) w.can_shape->calculateLocalInertia(btScalar(mass), inertia);
  CanBody c;
  c.motion = std::make_unique<btDefaultMotionState>(ToBt(T_table_can));
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass), c.motion.get(), w.can_shape.get(),
                                                inertia);
  info.m_friction = btScalar(w.def.can.friction);
  info.m_restitution = btScalar(w.def.can.restitution);
  c.body = std::make_unique<btRigidBody>(info);
  if (!dynamic)
    c.body->setCollisionFlags(c.body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  c.body->setActivationState(DISABLE_DEACTIVATION);
  const int id = int(w.cans.size());
  c.body->setUserIndex(id);
  c.body->setUserIndex2(int(Kind::kCan));
  c.spawn = c.from = c.to = T_table_can;
  c.view = {.T_table_can = T_table_can, .mode = mode};
  w.world.addRigidBody(c.body.get());
  w.cans.push_back(std::move(c));
  return id;
}

void World::SetCanTarget(int can, const Pose& T_table_can) { impl_->cans.at(can).to = T_table_can; }

void World::Tick() {
  Impl& w = *impl_;
  const double dt = w.def.substep_s();
  for (auto& k : w.kobitos) {
    k.seen = w.PerceptionOf(k);
    Decide(w.character, k.behaviour, w.StateOf(*k.body), k.seen, w.def.tick_s(), k.view.ai);
    const bool moving = k.view.ai.posture == Posture::kNormal && k.view.ai.action != Action::kIdle;
    k.body->setFriction(
        btScalar(moving ? w.character.friction_moving : w.character.friction_standing));
  }
  for (int step = 0; step < w.def.substeps; ++step) {
    const double f = double(step + 1) / w.def.substeps;
    for (auto& c : w.cans) {
      if (c.view.mode != CanMode::kKinematic) continue;
      Pose p{glm::mix(c.from.p, c.to.p, f), glm::slerp(c.from.q, c.to.q, f)};
      c.motion->setWorldTransform(ToBt(p));
    }
    for (auto& k : w.kobitos) {
      if (k.behaviour != Behaviour::kLimp) {
        Wrench u = Control(w.character, w.StateOf(*k.body), k.seen, k.view.ai);
        k.body->applyCentralForce(ToBt(u.force_n));
        k.body->applyTorque(ToBt(u.torque_nm));
      }
      if (!k.pushes.empty()) w.ApplyPushes(k, dt);
    }
    w.bullet->Step(dt);
    if (w.any_drive) w.PushDrives(dt);
  }
  for (auto& c : w.cans) c.from = c.to;
  w.ResetRunaways();
  w.UpdateViews();
  w.UpdateContacts();
  ++w.ticks;
  for (auto& c : w.cans)
    if (c.drive) c.drive->EndTick(double(w.ticks) / w.def.tick_hz);
}

void World::Push(int kobito, const KobitoPush& push) {
  impl_->kobitos.at(size_t(kobito)).pushes.push_back({push, push.duration_s});
}

void World::EnableDrive(int can, const DriveReach& reach) {
  Impl& w = *impl_;
  CanBody& c = w.cans.at(can);
  assert(c.view.mode == CanMode::kKinematic && "the prop drive couples a tracked (kinematic) can");
  if (!c.drive) c.drive.emplace(w.def, glm::length(w.character.gravity_m_s2), c.to, reach);
  w.any_drive = true;
}

void World::ObserveCan(int can, const TrackedCan& seen) {
  auto& drive = impl_->cans.at(can).drive;
  assert(drive && "ObserveCan needs EnableDrive");
  drive->Observe(seen);
}

const DriveView& World::drive(int can) const {
  const auto& drive = impl_->cans.at(can).drive;
  assert(drive && "drive() needs EnableDrive");
  return drive->view();
}

int World::kobito_count() const { return int(impl_->kobitos.size()); }
int World::can_count() const { return int(impl_->cans.size()); }
const KobitoView& World::kobito(int id) const { return impl_->kobitos.at(id).view; }
const CanView& World::can(int id) const { return impl_->cans.at(id).view; }
std::int64_t World::tick() const { return impl_->ticks; }
double World::time_s() const { return double(impl_->ticks) / impl_->def.tick_hz; }
const ResetCounts& World::resets() const { return impl_->resets; }
const WorldDef& World::def() const { return impl_->def; }

}  // namespace kobito::sim
