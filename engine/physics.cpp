#include "engine/physics.h"

#include "engine/collision_shapes.h"
#include "engine/errors.h"

#include <algorithm>
#include <array>

#include <BulletCollision/CollisionDispatch/btCompoundCollisionAlgorithm.h>
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <vector>

namespace skystop {
namespace {

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d Ei(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

/// Which manifold is which, independently of the order Bullet created them in: the object
/// the vehicle touches (its user index; the vehicle's is -1) and the vehicle's child shape
/// (body, rotor discs). Manifolds without points (they do nothing) sort last, in any order.
struct ManifoldKey {
  int empty = 1, object = -1, child = -1;
  bool operator<(const ManifoldKey& o) const {
    return empty != o.empty ? empty < o.empty : object != o.object ? object < o.object : child < o.child;
  }
};

ManifoldKey KeyOf(const btPersistentManifold& m, const btCollisionObject* vehicle) {
  ManifoldKey k;
  const bool vehicle_first = m.getBody0() == vehicle;
  k.object = (vehicle_first ? m.getBody1() : m.getBody0())->getUserIndex();
  if (m.getNumContacts() > 0) {
    k.empty = 0;
    // A point's index0 / index1 are the child shapes of the manifold's body0 / body1.
    k.child = vehicle_first ? m.getContactPoint(0).m_index0 : m.getContactPoint(0).m_index1;
  }
  return k;
}

/// Bullet's world, with the manifolds solved in a canonical order. Bullet solves them in the
/// order its dispatcher created them, which depends on the history of the pair cache; after
/// a Restore() that history is different. Sorting them by ManifoldKey before the solver
/// runs makes a step a function of the state alone (the order matters only when two
/// manifolds hold points in the same step).
class CanonicalWorld final : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  void SetVehicle(const btCollisionObject* v) { vehicle_ = v; }
  btScalar LocalTime() const { return m_localTime; }
  void SetLocalTime(btScalar t) { m_localTime = t; }

 protected:
  void solveConstraints(btContactSolverInfo& info) override {
    auto* d = static_cast<btCollisionDispatcher*>(getDispatcher());
    btPersistentManifold** m = d->getInternalManifoldPointer();
    const int n = d->getNumManifolds();
    std::sort(m, m + n, [this](const btPersistentManifold* a, const btPersistentManifold* b) {
      return KeyOf(*a, vehicle_) < KeyOf(*b, vehicle_);
    });
    for (int i = 0; i < n; ++i) m[i]->m_index1a = i;  // the dispatcher finds a manifold by it
    btDiscreteDynamicsWorld::solveConstraints(info);
  }

 private:
  const btCollisionObject* vehicle_ = nullptr;
};

}  // namespace

struct PhysicsSnapshot {
  btTransform world, interpolation, motion;
  btVector3 v, w, interpolation_v, interpolation_w;
  btScalar deactivation_time = 0, local_time = 0;
  std::array<double, 4> rotor_factor{};
  btVector3 wind{0, 0, 0};
  struct Points {
    ManifoldKey key;
    int n = 0;
    btManifoldPoint pts[MANIFOLD_CACHE_SIZE];
  };
  std::vector<Points> contacts;  ///< the vehicle's manifolds that hold points
};

struct Physics::Impl {
  const World* world;
  VehicleParams params;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  CanonicalWorld dynamics{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::vector<std::string> names;  // user index -> object name
  std::unique_ptr<btCompoundShape> hull;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  bool rotor_forces = true;
  std::array<double, 4> rotor_factor = {1.0, 1.0, 1.0, 1.0};
  btVector3 wind{0, 0, 0};

  Impl(const World& w, const VehicleParams& p) : world(&w), params(p) {
    dynamics.setGravity(btVector3(0, 0, -9.81));
    // The arena never moves: its bounding boxes are computed once, when added, and only the
    // vehicle's is updated each step (Bullet updates every active object's by default; the
    // arena's objects are marked asleep, which leaves their contacts with the always-awake
    // vehicle as they were).
    dynamics.setForceUpdateAllAabbs(false);
    // Ground plane z = 0.
    AddStatic(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0), btTransform::getIdentity(),
              "ground");
    for (const Obstacle& o : w.obstacles) {
      btTransform tf;
      AddStatic(MakeObstacleShape(o, &tf), tf, o.name);
    }
    // The vehicle: central body plus four rotor discs, centred on the centre of mass.
    hull = std::make_unique<btCompoundShape>();
    for (HullPart& part : MakeHullParts(p)) {
      hull->addChildShape(part.tf_B, part.shape.get());
      shapes.push_back(std::move(part.shape));
    }
    motion = std::make_unique<btDefaultMotionState>();
    btRigidBody::btRigidBodyConstructionInfo info(p.mass, motion.get(), hull.get(), Bt(p.inertia));
    info.m_linearDamping = 0;
    info.m_angularDamping = 0;
    body = std::make_unique<btRigidBody>(info);
    body->setActivationState(DISABLE_DEACTIVATION);
    body->setFlags(body->getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
    body->setUserIndex(-1);
    dynamics.addRigidBody(body.get());
    dynamics.SetVehicle(body.get());
  }

  ~Impl() {
    dynamics.removeRigidBody(body.get());
    for (auto& s : statics) dynamics.removeCollisionObject(s.get());
  }

  void AddStatic(std::unique_ptr<btCollisionShape> shape, const btTransform& tf,
                 const std::string& name) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setWorldTransform(tf);
    obj->setUserIndex(static_cast<int>(names.size()));
    obj->setActivationState(ISLAND_SLEEPING);
    names.push_back(name);
    dynamics.addCollisionObject(obj.get());
    statics.push_back(std::move(obj));
    shapes.push_back(std::move(shape));
  }
};

Physics::Physics(const World& world, const VehicleParams& params)
    : impl_(std::make_unique<Impl>(world, params)) {}
Physics::~Physics() = default;

void Physics::Reset(const Eigen::Vector3d& p, double yaw, RotorState* rotors) {
  btTransform tf = btTransform::getIdentity();
  tf.setOrigin(Bt(p));
  tf.setRotation(btQuaternion(btVector3(0, 0, 1), yaw));
  impl_->body->setWorldTransform(tf);
  impl_->motion->setWorldTransform(tf);
  impl_->body->setLinearVelocity(btVector3(0, 0, 0));
  impl_->body->setAngularVelocity(btVector3(0, 0, 0));
  impl_->body->clearForces();
  const VehicleParams& vp = impl_->params;
  const double hover = std::sqrt(vp.mass * 9.81 / (4 * vp.ThrustCoefficient()));
  rotors->omega.fill(hover);
  rotors->angle = {0.0, 0.7, 1.4, 2.1};
}

void Physics::SetRotorForcesEnabled(bool enabled) { impl_->rotor_forces = enabled; }
void Physics::SetRotorFactor(int i, double factor) { impl_->rotor_factor.at(static_cast<size_t>(i)) = factor; }
void Physics::SetWind(const Eigen::Vector3d& wind_W) { impl_->wind = Bt(wind_W); }

void Physics::Step(const RotorState& rotors, double dt) {
  btRigidBody& b = *impl_->body;
  const VehicleParams& p = impl_->params;
  const btMatrix3x3 R = b.getWorldTransform().getBasis();
  if (impl_->rotor_forces) {
    auto f = RotorThrusts(p, rotors);
    for (int i = 0; i < 4; ++i) f[i] *= impl_->rotor_factor[i];  // 1 unless a rotor fault
    double yaw_torque = 0;
    for (int i = 0; i < 4; ++i) {
      const btVector3 force = R * btVector3(0, 0, f[i]);
      b.applyForce(force, R * Bt(p.RotorPosition(i)));
      yaw_torque += -p.RotorSpin(i) * p.drag_torque_ratio * f[i];
    }
    b.applyTorque(R * btVector3(0, 0, yaw_torque));
  }
  // Linear aerodynamic drag in body axes.
  const btVector3 v_B = R.transpose() * (b.getLinearVelocity() - impl_->wind);
  const btVector3 drag_B(-p.linear_drag.x() * v_B.x(), -p.linear_drag.y() * v_B.y(),
                         -p.linear_drag.z() * v_B.z());
  b.applyCentralForce(R * drag_B);
  impl_->dynamics.stepSimulation(dt, 1, dt);
}

BodyState Physics::Body() const {
  const btRigidBody& b = *impl_->body;
  BodyState s;
  const btTransform& tf = b.getWorldTransform();
  s.p_W = Ei(tf.getOrigin());
  const btQuaternion q = tf.getRotation();
  s.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  s.v_W = Ei(b.getLinearVelocity());
  s.w_B = Ei(tf.getBasis().transpose() * b.getAngularVelocity());
  return s;
}

void Physics::SetBody(const BodyState& s) {
  btTransform tf = btTransform::getIdentity();
  tf.setOrigin(Bt(s.p_W));
  const Eigen::Quaterniond q = s.q_WB.normalized();
  tf.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  btRigidBody& b = *impl_->body;
  b.setCenterOfMassTransform(tf);  // the world inertia tensor follows the new attitude
  impl_->motion->setWorldTransform(tf);
  b.setLinearVelocity(Bt(s.v_W));
  b.setAngularVelocity(tf.getBasis() * Bt(s.w_B));
  b.clearForces();
}

int PhysicsState::ContactPoints() const {
  int n = 0;
  if (snapshot)
    for (const PhysicsSnapshot::Points& p : snapshot->contacts) n += p.n;
  return n;
}

PhysicsState Physics::Save() const {
  auto s = std::make_shared<PhysicsSnapshot>();
  const btRigidBody& b = *impl_->body;
  s->world = b.getWorldTransform();
  s->interpolation = b.getInterpolationWorldTransform();
  impl_->motion->getWorldTransform(s->motion);
  s->v = b.getLinearVelocity();
  s->w = b.getAngularVelocity();
  s->interpolation_v = b.getInterpolationLinearVelocity();
  s->interpolation_w = b.getInterpolationAngularVelocity();
  s->deactivation_time = b.getDeactivationTime();
  s->local_time = impl_->dynamics.LocalTime();
  s->rotor_factor = impl_->rotor_factor;
  s->wind = impl_->wind;
  btCollisionDispatcher& d = impl_->dispatcher;
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold& man = *d.getManifoldByIndexInternal(m);
    if (man.getNumContacts() == 0) continue;
    if (man.getBody0() != impl_->body.get() && man.getBody1() != impl_->body.get()) continue;
    PhysicsSnapshot::Points p;
    p.key = KeyOf(man, impl_->body.get());
    p.n = man.getNumContacts();
    for (int k = 0; k < p.n; ++k) p.pts[k] = man.getContactPoint(k);
    s->contacts.push_back(p);
  }
  return PhysicsState{std::move(s)};
}

void Physics::Restore(const PhysicsState& state) {
  SKYSTOP_CHECK(state.snapshot != nullptr);
  const PhysicsSnapshot& s = *state.snapshot;
  Impl& im = *impl_;
  btRigidBody& b = *im.body;
  // Out of the world and back: a fresh broadphase proxy finds its pairs at once (an old one
  // would find new pairs only once it left its fattened box), and the pairs' manifolds go.
  im.dynamics.removeRigidBody(&b);
  b.setLinearVelocity(s.v);  // (before the transform, which copies them as Bullet's step does)
  b.setAngularVelocity(s.w);
  b.setCenterOfMassTransform(s.world);  // the world inertia tensor follows the attitude
  b.setInterpolationWorldTransform(s.interpolation);
  b.setInterpolationLinearVelocity(s.interpolation_v);
  b.setInterpolationAngularVelocity(s.interpolation_w);
  b.setDeactivationTime(s.deactivation_time);
  b.clearForces();
  im.motion->setWorldTransform(s.motion);
  im.dynamics.addRigidBody(&b);
  im.dynamics.SetLocalTime(s.local_time);
  im.rotor_factor = s.rotor_factor;
  im.wind = s.wind;
  // The contact points Bullet kept: find the vehicle's pairs and their manifolds as the
  // next step's collision detection will (same pose, same pairs), empty them, and copy the
  // saved points into the ones that had some. A manifold saved with points whose child shape
  // no longer overlaps is not found here, and the next step would have dropped it anyway.
  im.dynamics.performDiscreteCollisionDetection();
  btOverlappingPairCache* pairs = im.broadphase.getOverlappingPairCache();
  btManifoldArray manifolds;
  for (int i = 0; i < pairs->getNumOverlappingPairs(); ++i) {
    const btBroadphasePair& pair = pairs->getOverlappingPairArray()[i];
    const auto* a = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
    const auto* c = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
    if ((a != &b && c != &b) || pair.m_algorithm == nullptr) continue;
    auto* compound = dynamic_cast<btCompoundCollisionAlgorithm*>(pair.m_algorithm);
    SKYSTOP_CHECK(compound != nullptr);  // the vehicle is a compound shape
    const int other = (a == &b ? c : a)->getUserIndex();
    for (int child = 0; child < im.hull->getNumChildShapes(); ++child) {
      btCollisionAlgorithm* alg = compound->getChildAlgorithm(child);
      if (alg == nullptr) continue;
      manifolds.resize(0);
      alg->getAllContactManifolds(manifolds);
      for (int k = 0; k < manifolds.size(); ++k) {
        btPersistentManifold* man = manifolds[k];
        man->clearManifold();
        for (const PhysicsSnapshot::Points& p : s.contacts) {
          if (p.key.object != other || p.key.child != child) continue;
          man->setNumContacts(p.n);
          for (int j = 0; j < p.n; ++j) man->getContactPoint(j) = p.pts[j];
        }
      }
    }
  }
}

Contact Physics::FirstContact() const {
  // Of every point that counts, the deepest (the manifolds are in canonical order, so ties
  // go the same way however Bullet found the pairs).
  Contact c;
  double deepest = 0;
  btCollisionDispatcher& d = impl_->dispatcher;
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold* man = d.getManifoldByIndexInternal(m);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* o = man->getBody1();
    const bool a_is_vehicle = a == impl_->body.get();
    if (!a_is_vehicle && o != impl_->body.get()) continue;
    const btCollisionObject* other = a_is_vehicle ? o : a;
    for (int k = 0; k < man->getNumContacts(); ++k) {
      const btManifoldPoint& pt = man->getContactPoint(k);
      // Bullet's solver acts on points within the shapes' margins before they interpenetrate:
      // a point it pushed on, or one within 2 mm, is a contact (otherwise the vehicle is
      // stopped by the obstacle steps before the collision would be reported).
      if (pt.getDistance() > 2e-3 && pt.getAppliedImpulse() <= 0.0) continue;
      if (c.touching && !(pt.getDistance() < deepest)) continue;
      c.touching = true;
      deepest = pt.getDistance();
      c.p_W = Ei(a_is_vehicle ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      const int idx = other->getUserIndex();
      c.object = (idx >= 0 && idx < static_cast<int>(impl_->names.size())) ? impl_->names[idx]
                                                                           : "unknown";
    }
  }
  return c;
}

}  // namespace skystop
