#include "engine/phantom_body.h"

#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace ctcr::engine {

namespace {
constexpr double kMm = 1e-3;
// Bullet's explicit spring (btGeneric6DofSpring2Constraint) is sampled well when
// omega h <= 0.25 (above it Bullet would soften the spring itself, "limitIfNeeded");
// 0.2 keeps a margin, and its static deflection is F/k exactly at any h.
constexpr double kMaxOmegaH = 0.2;
// A sleeping phantom wakes when its loads, averaged over sleep_after_s, stray from those
// it fell asleep under by wake_load_N, or at once when one step's stray by this many
// times that: a seeded pool's landing (twice its weight for ~10 ms) averages out, a
// tube's push does not wait.
constexpr double kWakeSpike = 5.0;
// More sub-steps than this per world step means a mount far stiffer than a clamp.
constexpr int kMaxSubsteps = 1000;
// On the table the contact is rigid, held by Bullet's Baumgarte projection, which lets a
// resting block sink until erp times the depth undoes one sub-step's fall, g h^2: at
// 0.5 ms and erp 0.8, 3 um (at Bullet's 1/60 s and 0.2 it would be 14 mm).
constexpr double kTableSubstepS = 0.5e-3;
constexpr double kTableErp = 0.8;
// Convex hull margin: Bullet's 4 cm default is larger than the phantom; 0.1 mm is below
// the mesh cell (0.5 mm) and the plane is lowered by it, so the block rests at X_W_P0.
constexpr double kHullMarginM = 1e-4;

btVector3 ToBt(const Eigen::Vector3d& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}
Eigen::Vector3d FromBt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btMatrix3x3 ToBt(const Eigen::Matrix3d& R) {
  return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}
btTransform ToBt(const Eigen::Isometry3d& X) {
  return btTransform(ToBt(Eigen::Matrix3d(X.linear())), ToBt(Eigen::Vector3d(X.translation())));
}
Eigen::Isometry3d FromBt(const btTransform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = b[r][c];
  // Bullet stores float; re-orthonormalise so downstream frames stay rigid.
  X.linear() = Eigen::Quaterniond(X.linear()).normalized().toRotationMatrix();
  X.translation() = FromBt(t.getOrigin());
  return X;
}

// The centre-of-mass frame C on principal axes, in P (right-handed).
Eigen::Isometry3d PrincipalFrame(const MassProperties& m, Eigen::Vector3d* I_principal) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.I_com_P);
  Eigen::Matrix3d R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  *I_principal = eig.eigenvalues();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = m.p_P_com;
  return X;
}

// The spring-damper whose springs act at once: Bullet's "infinite error" mode applies
// exactly the spring's impulse each sub-step, not one weakened where other forces
// already push the same way (btGeneric6DofSpring2Constraint.cpp, get_limit_motor_info2).
class MountConstraint : public btGeneric6DofSpring2Constraint {
 public:
  MountConstraint(btRigidBody& anchor, btRigidBody& body, const btTransform& in_anchor,
                  const btTransform& in_body)
      : btGeneric6DofSpring2Constraint(anchor, body, in_anchor, in_body, RO_XYZ) {
    m_flags |= BT_6DOF_FLAGS_USE_INFINITE_ERROR;
  }
};

std::string Num(double v) { return std::to_string(v); }

void CheckConfig(const PhantomBodyConfig& c, const PhantomMotionConfig& motion, double dt_s) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("PhantomBody: phantom." + what);
  };
  if (c.mount != "clamped" && c.mount != "table") fail("mount = '" + c.mount + "' must be clamped or table");
  if (!(c.density_kg_per_m3 > 0)) fail("density_kg_per_m3 = " + Num(c.density_kg_per_m3) + " must be > 0");
  if (!(c.mount_stiffness_N_per_m > 0))
    fail("mount_stiffness_N_per_m = " + Num(c.mount_stiffness_N_per_m) + " must be > 0");
  if (!(c.mount_angular_stiffness_N_m_per_rad > 0))
    fail("mount_angular_stiffness_N_m_per_rad = " + Num(c.mount_angular_stiffness_N_m_per_rad) +
         " must be > 0");
  if (c.mount_damping_ratio < 0 || c.mount_angular_damping_ratio < 0)
    fail("mount_*damping_ratio must be >= 0");
  if (c.mount == "table" && motion.moving())
    throw std::invalid_argument(
        "PhantomBody: phantom_motion.amplitude_mm must be 0 with phantom.mount: table (no anchor)");
  if (!(dt_s > 0)) throw std::invalid_argument("PhantomBody: dt_s = " + Num(dt_s) + " must be > 0");
}
}  // namespace

struct PhantomBody::Impl {
  // Bullet's world, single-threaded and stepped at a fixed sub-step: deterministic.
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btConvexHullShape> hull;
  std::unique_ptr<btDefaultMotionState> motion_state;
  std::unique_ptr<btRigidBody> body;
  // Clamped: the anchor (static, or kinematic under phantom_motion) and the spring.
  std::unique_ptr<btSphereShape> anchor_shape;
  std::unique_ptr<btDefaultMotionState> anchor_state;
  std::unique_ptr<btRigidBody> anchor;
  std::unique_ptr<MountConstraint> mount;
  btJointFeedback feedback;
  // Table: a static plane.
  std::unique_ptr<btStaticPlaneShape> plane_shape;
  std::unique_ptr<btRigidBody> plane;

  PhantomBodyConfig cfg;
  PhantomMotionConfig motion;
  MassProperties mass;
  Eigen::Isometry3d X_P_C = Eigen::Isometry3d::Identity();  // Bullet's body frame in P
  Eigen::Isometry3d X_W_P0 = Eigen::Isometry3d::Identity();
  Eigen::Vector3d g_W = Eigen::Vector3d::Zero();
  double size_m = 0.0;  // farthest hull vertex from the centre of mass
  double dt_s = 0.004;
  double t_s = 0.0;
  int substeps = 1;

  // Loads for the next step: force and torque about the centre of mass, world frame.
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero(), torque_com_W = Eigen::Vector3d::Zero();
  // Sleep (PhantomBodyConfig::sleep_speed_mm_per_s): the loads it went quiet (or fell
  // asleep) under, and asleep, the last sleep_after_s of loads.
  bool asleep = false;
  double quiet_s = 0.0;
  Eigen::Vector3d quiet_force_W = Eigen::Vector3d::Zero(), quiet_torque_W = Eigen::Vector3d::Zero();
  std::deque<std::pair<Eigen::Vector3d, Eigen::Vector3d>> recent;

  ~Impl() {
    if (mount) world.removeConstraint(mount.get());
    if (anchor) world.removeRigidBody(anchor.get());
    if (plane) world.removeRigidBody(plane.get());
    if (body) world.removeRigidBody(body.get());
  }

  Eigen::Isometry3d AnchorPose(double t) const {  // of C's rest pose, under the script
    Eigen::Isometry3d X = X_W_P0;
    if (motion.moving()) {
      const double phase = std::sin(2.0 * std::numbers::pi * t / motion.period_s);
      X.translation() += Eigen::Vector3d(motion.amplitude_mm.data()) * kMm * phase;
    }
    return X * X_P_C;
  }
  Eigen::Isometry3d X_W_C() const { return FromBt(body->getWorldTransform()); }

  void MakeBody(const scenes::TriangleMesh& mesh_P);
  void MakeClamp();
  void MakeTable();
  Eigen::Vector3d ClampReaction() const { return FromBt(feedback.m_appliedForceBodyB); }
  Eigen::Vector3d TableReaction(double h) const;
  bool Near(const Eigen::Vector3d& F, const Eigen::Vector3d& tau, double factor) const {
    return (F - quiet_force_W).norm() <= factor * cfg.wake_load_N &&
           (tau - quiet_torque_W).norm() <= factor * cfg.wake_load_N * size_m;
  }
  bool LoadsSteady() const { return Near(force_W, torque_com_W, 1.0); }
  bool MayStayAsleep();
  void UpdateSleep();
  bool MaySleep() const { return cfg.sleep_speed_mm_per_s > 0.0 && !motion.moving(); }
  std::size_t WindowSteps() const { return std::size_t(std::max(1.0, std::round(cfg.sleep_after_s / dt_s))); }
  void FallAsleep() {  // the window starts full of the loads it sleeps under
    asleep = true;
    recent.assign(WindowSteps(), {quiet_force_W, quiet_torque_W});
    body->setLinearVelocity(btVector3(0, 0, 0));
    body->setAngularVelocity(btVector3(0, 0, 0));
  }
};

void PhantomBody::Impl::MakeBody(const scenes::TriangleMesh& mesh_P) {
  mass = ComputeMassProperties(mesh_P, cfg.density_kg_per_m3);
  Eigen::Vector3d I_principal;
  X_P_C = PrincipalFrame(mass, &I_principal);
  // The convex hull in C: Bullet's dynamic bodies take convex shapes (its BVH triangle
  // mesh is static only); the hull is the cube, the cavities being open at the top.
  const Eigen::Isometry3d X_C_P = X_P_C.inverse();
  std::vector<double> coords;
  coords.reserve(3 * mesh_P.vertices.size());
  for (const auto& v : mesh_P.vertices) {
    const Eigen::Vector3d c = X_C_P * v;
    coords.insert(coords.end(), {c.x(), c.y(), c.z()});
  }
  btConvexHullComputer computer;
  computer.compute(coords.data(), 3 * sizeof(double), int(mesh_P.vertices.size()), 0, 0);
  hull = std::make_unique<btConvexHullShape>();
  for (int i = 0; i < computer.vertices.size(); ++i) {
    hull->addPoint(computer.vertices[i], false);
    size_m = std::max(size_m, double(computer.vertices[i].length()));
  }
  hull->recalcLocalAabb();
  hull->setMargin(btScalar(kHullMarginM));
  motion_state = std::make_unique<btDefaultMotionState>(ToBt(X_W_P0 * X_P_C));
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass.mass_kg), motion_state.get(), hull.get(),
                                                ToBt(I_principal));
  info.m_friction = btScalar(cfg.table_friction);
  body = std::make_unique<btRigidBody>(info);
  body->setActivationState(DISABLE_DEACTIVATION);  // it sleeps by its own rule (UpdateSleep)
  world.addRigidBody(body.get());
}

void PhantomBody::Impl::MakeClamp() {
  const double m = mass.mass_kg;
  const Eigen::Isometry3d X_W_C0 = X_W_P0 * X_P_C;
  anchor_shape = std::make_unique<btSphereShape>(btScalar(1e-3));
  anchor_state = std::make_unique<btDefaultMotionState>(ToBt(X_W_C0));
  anchor = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0, anchor_state.get(), anchor_shape.get()));
  if (motion.moving()) {
    anchor->setCollisionFlags(anchor->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    anchor->setActivationState(DISABLE_DEACTIVATION);
  }
  world.addRigidBody(anchor.get(), 0, 0);  // collides with nothing
  // Both constraint frames at the centre of mass with world axes at rest: each spring
  // acts along (about) one world axis, and a push through the centre only translates.
  btTransform frame(ToBt(Eigen::Matrix3d(X_W_C0.linear().transpose())), btVector3(0, 0, 0));
  mount = std::make_unique<MountConstraint>(*anchor, *body, frame, frame);
  mount->setLinearLowerLimit(btVector3(1, 1, 1));  // lower > upper: free, held by the springs only
  mount->setLinearUpperLimit(btVector3(-1, -1, -1));
  mount->setAngularLowerLimit(btVector3(1, 1, 1));
  mount->setAngularUpperLimit(btVector3(-1, -1, -1));
  // Inertia about each world axis as Bullet's spring sees it (1 / |I^-1 e_i|).
  const Eigen::Matrix3d R = X_W_C0.linear();
  Eigen::Vector3d I_principal(1.0 / body->getInvInertiaDiagLocal().x(),
                              1.0 / body->getInvInertiaDiagLocal().y(),
                              1.0 / body->getInvInertiaDiagLocal().z());
  const Eigen::Matrix3d I_inv_W = R * I_principal.cwiseInverse().asDiagonal() * R.transpose();
  const double k = cfg.mount_stiffness_N_per_m, kr = cfg.mount_angular_stiffness_N_m_per_rad;
  double omega = std::sqrt(k / m);
  for (int i = 0; i < 3; ++i) {
    const double I_i = 1.0 / I_inv_W.col(i).norm();
    omega = std::max(omega, std::sqrt(kr / I_i));
    mount->enableSpring(i, true);
    mount->setStiffness(i, btScalar(k), false);
    mount->setDamping(i, btScalar(2.0 * cfg.mount_damping_ratio * std::sqrt(k * m)), false);
    // Preloaded with the phantom's weight: it hangs at X_W_P0 (spring on B: -k (x - e)).
    mount->setEquilibriumPoint(i, btScalar(-m * g_W[i] / k));
    mount->enableSpring(i + 3, true);
    mount->setStiffness(i + 3, btScalar(kr), false);
    mount->setDamping(i + 3, btScalar(2.0 * cfg.mount_angular_damping_ratio * std::sqrt(kr * I_i)), false);
    mount->setEquilibriumPoint(i + 3, 0);
  }
  substeps = std::max(1, int(std::ceil(omega * dt_s / kMaxOmegaH)));
  if (substeps > kMaxSubsteps)
    throw std::invalid_argument("PhantomBody: phantom.mount_stiffness_N_per_m (" + Num(k) +
                                ") or mount_angular_stiffness_N_m_per_rad (" + Num(kr) +
                                ") gives a natural frequency of " + Num(omega / (2 * std::numbers::pi)) +
                                " Hz, which needs more than " + std::to_string(kMaxSubsteps) +
                                " sub-steps per world step; soften the mount");
  mount->setJointFeedback(&feedback);
  mount->enableFeedback(true);
  world.addConstraint(mount.get(), true);
}

void PhantomBody::Impl::MakeTable() {
  // The plane under the hull's lowest point (less the margin): the block rests at X_W_P0.
  const btTransform X = body->getWorldTransform();
  const Eigen::Vector3d up = -g_W.normalized();
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < hull->getNumPoints(); ++i)
    lowest = std::min(lowest, up.dot(FromBt(X * hull->getUnscaledPoints()[i])));
  plane_shape = std::make_unique<btStaticPlaneShape>(ToBt(up), btScalar(lowest - kHullMarginM));
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, plane_shape.get());
  info.m_friction = 1.0;  // Bullet multiplies the two: the phantom's table_friction rules
  plane = std::make_unique<btRigidBody>(info);
  world.addRigidBody(plane.get());
  world.getSolverInfo().m_erp = btScalar(kTableErp);  // only contacts use it here: no joint
  // Friction along both tangents: below |v|^2 = FLT_EPSILON (0.3 mm/s here, not slow for a
  // phantom) Bullet picks one arbitrary tangent, and the block slid freely along the other.
  world.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  substeps = std::max(1, int(std::ceil(dt_s / kTableSubstepS - 1e-9)));
}

Eigen::Vector3d PhantomBody::Impl::TableReaction(double h) const {
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  const int n = dispatcher.getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
    const bool first = m->getBody0() == body.get();
    if (!first && m->getBody1() != body.get()) continue;
    // Bullet's impulses act on body 0 along the contact normal and friction directions.
    for (int j = 0; j < m->getNumContacts(); ++j) {
      const btManifoldPoint& p = m->getContactPoint(j);
      const btVector3 J = p.m_normalWorldOnB * p.getAppliedImpulse() +
                          p.m_lateralFrictionDir1 * p.m_appliedImpulseLateral1 +
                          p.m_lateralFrictionDir2 * p.m_appliedImpulseLateral2;
      F += (first ? 1.0 : -1.0) * FromBt(J);
    }
  }
  return F / h;
}

bool PhantomBody::Impl::MayStayAsleep() {
  if (!Near(force_W, torque_com_W, kWakeSpike)) return false;
  recent.emplace_back(force_W, torque_com_W);
  if (recent.size() > WindowSteps()) recent.pop_front();
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), tau = Eigen::Vector3d::Zero();
  for (const auto& [f, t] : recent) {
    F += f;
    tau += t;
  }
  return Near(F / double(recent.size()), tau / double(recent.size()), 1.0);
}

void PhantomBody::Impl::UpdateSleep() {
  const double v_sleep = cfg.sleep_speed_mm_per_s * kMm;
  const double v = FromBt(body->getLinearVelocity()).norm();
  const double w = FromBt(body->getAngularVelocity()).norm() * size_m;  // the fastest point's share
  if (!MaySleep() || v >= v_sleep || w >= v_sleep || !LoadsSteady()) {
    quiet_s = 0.0;
    quiet_force_W = force_W;
    quiet_torque_W = torque_com_W;
    return;
  }
  quiet_s += dt_s;
  if (quiet_s >= cfg.sleep_after_s - 1e-12) FallAsleep();
}

PhantomBody::PhantomBody(const scenes::TriangleMesh& mesh_P, const Eigen::Isometry3d& X_W_P0,
                         const PhantomBodyConfig& body, const PhantomMotionConfig& motion,
                         const Eigen::Vector3d& g_W, double dt_s)
    : impl_(std::make_unique<Impl>()) {
  CheckConfig(body, motion, dt_s);
  Impl& m = *impl_;
  m.cfg = body;
  m.motion = motion;
  m.X_W_P0 = X_W_P0;
  m.g_W = g_W;
  m.dt_s = dt_s;
  m.world.setGravity(ToBt(g_W));
  m.MakeBody(mesh_P);
  if (body.mount == "clamped")
    m.MakeClamp();
  else
    m.MakeTable();
  reaction_W_ = -m.mass.mass_kg * g_W;  // at rest on its mount
}

PhantomBody::~PhantomBody() = default;

void PhantomBody::SetRestLoad(const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  Impl& m = *impl_;
  const Eigen::Vector3d tau_com = torque_W + (X_W_P().translation() - p_W_com()).cross(force_W);
  if (m.mount) {
    // Spring on the body: -k (x - e) along each axis: e = -(load) / k holds it at x = 0.
    const Eigen::Vector3d F = m.mass.mass_kg * m.g_W + force_W;
    for (int i = 0; i < 3; ++i) {
      m.mount->setEquilibriumPoint(i, btScalar(-F[i] / m.cfg.mount_stiffness_N_per_m));
      // Bullet's angular rows count the angle the other way (B's turn seen from A, their
      // Jacobian's sign flipped): a torque tau rests at e = +tau / k (tested).
      m.mount->setEquilibriumPoint(i + 3, btScalar(tau_com[i] / m.cfg.mount_angular_stiffness_N_m_per_rad));
    }
  }
  m.quiet_force_W = force_W;
  m.quiet_torque_W = tau_com;
  if (m.MaySleep()) m.FallAsleep();
  reaction_W_ = -(m.mass.mass_kg * m.g_W + force_W);
}

void PhantomBody::AddForce(const Eigen::Vector3d& p_W, const Eigen::Vector3d& F_W) {
  impl_->force_W += F_W;
  impl_->torque_com_W += (p_W - p_W_com()).cross(F_W);
}

void PhantomBody::AddWrench(const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  const Eigen::Vector3d p_W_P = X_W_P().translation();
  impl_->force_W += force_W;
  impl_->torque_com_W += torque_W + (p_W_P - p_W_com()).cross(force_W);
}

void PhantomBody::StepTo(double t_s) {
  Impl& m = *impl_;
  if (!(t_s > m.t_s))
    throw std::invalid_argument("PhantomBody::StepTo: t_s = " + Num(t_s) + " must be after the last step's " +
                                Num(m.t_s));
  if (m.asleep && !m.MayStayAsleep()) {
    m.asleep = false;
    m.quiet_s = 0.0;
  }
  if (m.asleep) {
    reaction_W_ = -(m.mass.mass_kg * m.g_W + m.force_W);  // statics: the mount holds it all
  } else {
    const double h = (t_s - m.t_s) / m.substeps;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i = 0; i < m.substeps; ++i) {
      if (m.anchor && m.motion.moving())
        m.anchor_state->setWorldTransform(ToBt(m.AnchorPose(m.t_s + (i + 1) * h)));
      m.body->applyCentralForce(ToBt(m.force_W));
      m.body->applyTorque(ToBt(m.torque_com_W));
      // One fixed sub-step (maxSubSteps 0: exactly h, no interpolation); forces are
      // cleared after it, gravity re-applied by Bullet.
      m.world.stepSimulation(btScalar(h), 0);
      sum += m.mount ? m.ClampReaction() : m.TableReaction(h);
    }
    reaction_W_ = sum / m.substeps;
    m.UpdateSleep();
  }
  m.t_s = t_s;
  m.force_W.setZero();
  m.torque_com_W.setZero();
}

Eigen::Isometry3d PhantomBody::X_W_P() const { return impl_->X_W_C() * impl_->X_P_C.inverse(); }
Eigen::Vector3d PhantomBody::p_W_com() const { return FromBt(impl_->body->getWorldTransform().getOrigin()); }
Eigen::Vector3d PhantomBody::v_W_com() const { return FromBt(impl_->body->getLinearVelocity()); }
Eigen::Vector3d PhantomBody::w_W() const { return FromBt(impl_->body->getAngularVelocity()); }
Eigen::Vector3d PhantomBody::v_W() const {
  return v_W_com() + w_W().cross(X_W_P().translation() - p_W_com());
}
const MassProperties& PhantomBody::mass_properties() const { return impl_->mass; }
int PhantomBody::substeps() const { return impl_->substeps; }
bool PhantomBody::asleep() const { return impl_->asleep; }

}  // namespace ctcr::engine
