#include "engine/phantom_body.h"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <numbers>

namespace ctcr::engine {

namespace {
btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  btMatrix3x3 b(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return btTransform(b, btVector3(X.translation().x(), X.translation().y(), X.translation().z()));
}
Eigen::Isometry3d FromBt(const btTransform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = b[r][c];
  X.translation() = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z());
  return X;
}
}  // namespace

struct PhantomBody::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btTriangleMesh triangles;
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  std::unique_ptr<btDefaultMotionState> motion_state;
  std::unique_ptr<btRigidBody> body;
  Eigen::Isometry3d X_W_P0;
  PhantomMotionConfig motion;
  double dt_s = 0.004;
  double t_s = 0.0;

  Eigen::Vector3d Offset(double t) const {
    const double phase = std::sin(2.0 * std::numbers::pi * t / motion.period_s);
    return Eigen::Vector3d(motion.amplitude_mm[0], motion.amplitude_mm[1], motion.amplitude_mm[2]) *
           1e-3 * phase;
  }
  ~Impl() {
    if (body) world.removeRigidBody(body.get());
  }
};

PhantomBody::PhantomBody(const scenes::TriangleMesh& mesh_P, const Eigen::Isometry3d& X_W_P0,
                         const PhantomMotionConfig& motion, double dt_s)
    : impl_(std::make_unique<Impl>()) {
  impl_->X_W_P0 = X_W_P0;
  impl_->motion = motion;
  impl_->dt_s = dt_s;
  impl_->world.setGravity(btVector3(0, 0, -9.81));
  for (const auto& t : mesh_P.triangles) {
    const auto& a = mesh_P.vertices[t[0]];
    const auto& b = mesh_P.vertices[t[1]];
    const auto& c = mesh_P.vertices[t[2]];
    impl_->triangles.addTriangle(btVector3(a.x(), a.y(), a.z()), btVector3(b.x(), b.y(), b.z()),
                                 btVector3(c.x(), c.y(), c.z()));
  }
  impl_->shape = std::make_unique<btBvhTriangleMeshShape>(&impl_->triangles, true);
  impl_->motion_state = std::make_unique<btDefaultMotionState>(ToBt(X_W_P0));
  // Mass 0: static or kinematic; Bullet never integrates it, the script does.
  btRigidBody::btRigidBodyConstructionInfo info(0.0, impl_->motion_state.get(), impl_->shape.get());
  impl_->body = std::make_unique<btRigidBody>(info);
  if (motion.moving()) {
    impl_->body->setCollisionFlags(impl_->body->getCollisionFlags() |
                                   btCollisionObject::CF_KINEMATIC_OBJECT);
    impl_->body->setActivationState(DISABLE_DEACTIVATION);
  }
  impl_->world.addRigidBody(impl_->body.get());
}

PhantomBody::~PhantomBody() = default;

void PhantomBody::StepTo(double t_s) {
  if (impl_->motion.moving()) {
    Eigen::Isometry3d X = impl_->X_W_P0;
    X.translation() += impl_->Offset(t_s);
    v_W_ = (impl_->Offset(t_s) - impl_->Offset(impl_->t_s)) / std::max(t_s - impl_->t_s, 1e-12);
    impl_->motion_state->setWorldTransform(ToBt(X));
  }
  impl_->t_s = t_s;
  // One fixed internal step of exactly dt: no interpolation, deterministic.
  impl_->world.stepSimulation(static_cast<btScalar>(impl_->dt_s), 1, static_cast<btScalar>(impl_->dt_s));
}

Eigen::Isometry3d PhantomBody::X_W_P() const {
  btTransform t;
  if (impl_->motion.moving())
    impl_->motion_state->getWorldTransform(t);
  else
    t = impl_->body->getWorldTransform();
  Eigen::Isometry3d X = FromBt(t);
  // Bullet stores float; re-orthonormalise so downstream frames stay rigid.
  Eigen::Quaterniond q(X.linear());
  X.linear() = q.normalized().toRotationMatrix();
  return X;
}

}  // namespace ctcr::engine
