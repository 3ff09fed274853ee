#include "engine/collision.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ctcr::engine {
namespace {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

// Shortest capsule FCL is given as a capsule; shorter ones become spheres (a
// zero-length FCL capsule degenerates inside GJK).
constexpr double kMinCapsuleLength = 1e-9;  // m

// Pose of an FCL capsule (axis = local z, centred) spanning a..b.
fcl::Transform3d CapsulePose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = 0.5 * (a + b);
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized())
                   .toRotationMatrix();
  return X;
}

double ArcLengthAt(const TubeCapsule& c, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d ab = c.p_W_b - c.p_W_a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p_W - c.p_W_a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return c.s0_m + t * (c.s1_m - c.s0_m);
}

}  // namespace

std::string ToString(CollisionTube tube) {
  switch (tube) {
    case CollisionTube::kInner: return "inner";
    case CollisionTube::kMiddle: return "middle";
    case CollisionTube::kOuter: return "outer";
  }
  return "unknown";
}

struct PhantomCollider::Impl {
  std::shared_ptr<Bvh> model;
  std::unique_ptr<fcl::CollisionObjectd> object;
};

PhantomCollider::PhantomCollider(const scenes::TriangleMesh& mesh_P) : impl_(new Impl) {
  if (mesh_P.triangles.empty() || mesh_P.vertices.empty())
    throw std::invalid_argument("PhantomCollider: the phantom mesh is empty");
  std::vector<fcl::Vector3d> vertices(mesh_P.vertices.begin(), mesh_P.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh_P.triangles.size());
  for (const Eigen::Vector3i& t : mesh_P.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  impl_->model = std::make_shared<Bvh>();
  impl_->model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  impl_->model->addSubModel(vertices, triangles);
  impl_->model->endModel();
  impl_->object = std::make_unique<fcl::CollisionObjectd>(impl_->model);
  SetPose(Eigen::Isometry3d::Identity());
}

PhantomCollider::~PhantomCollider() = default;
PhantomCollider::PhantomCollider(PhantomCollider&&) noexcept = default;
PhantomCollider& PhantomCollider::operator=(PhantomCollider&&) noexcept = default;

void PhantomCollider::SetPose(const Eigen::Isometry3d& X_W_phantom) {
  X_W_phantom_ = X_W_phantom;
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = X_W_phantom.linear();
  X.translation() = X_W_phantom.translation();
  impl_->object->setTransform(X);
  impl_->object->computeAABB();
}

CollisionResult PhantomCollider::Check(const std::vector<TubeCapsule>& body,
                                       const CollisionRequest& request) const {
  CollisionResult result;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> shapes;
  shapes.reserve(body.size());
  for (std::size_t i = 0; i < body.size(); ++i) {
    const TubeCapsule& c = body[i];
    const double len = (c.p_W_b - c.p_W_a).norm();
    if (len < kMinCapsuleLength) {
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = 0.5 * (c.p_W_a + c.p_W_b);
      shapes.push_back(std::make_unique<fcl::CollisionObjectd>(
          std::make_shared<fcl::Sphered>(c.radius_m), X));
    } else {
      shapes.push_back(std::make_unique<fcl::CollisionObjectd>(
          std::make_shared<fcl::Capsuled>(c.radius_m, len), CapsulePose(c.p_W_a, c.p_W_b)));
    }
    fcl::CollisionObjectd& shape = *shapes.back();
    shape.computeAABB();

    fcl::CollisionRequestd creq(static_cast<std::size_t>(std::max(1, request.max_contacts_per_capsule)),
                                /*enable_contact=*/true);
    fcl::CollisionResultd cres;
    fcl::collide(impl_->object.get(), &shape, creq, cres);
    if (!cres.isCollision()) continue;
    CapsuleContact contact;
    contact.capsule_index = static_cast<int>(i);
    contact.tube = c.tube;
    contact.penetration_m = -1.0;
    for (std::size_t k = 0; k < cres.numContacts(); ++k) {
      const fcl::Contactd& ct = cres.getContact(k);
      if (ct.penetration_depth > contact.penetration_m) {
        contact.penetration_m = ct.penetration_depth;
        contact.p_W_contact = ct.pos;
      }
    }
    contact.penetration_m = std::max(0.0, contact.penetration_m);
    contact.s_m = ArcLengthAt(c, contact.p_W_contact);
    result.contacts.push_back(contact);
    if (!result.in_contact || contact.penetration_m > result.deepest.penetration_m)
      result.deepest = contact;
    result.in_contact = true;
  }
  if (result.in_contact) {
    result.min_clearance_m = 0.0;
    return result;
  }
  if (!request.compute_clearance) return result;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    fcl::DistanceRequestd dreq;
    dreq.enable_nearest_points = false;  // FCL 0.7 returns them in the wrong order/frame
    fcl::DistanceResultd dres;
    fcl::distance(impl_->object.get(), shapes[i].get(), dreq, dres);
    if (dres.min_distance < result.min_clearance_m) {
      result.min_clearance_m = dres.min_distance;
      result.clearance_capsule_index = static_cast<int>(i);
    }
  }
  return result;
}

ContactEventLog::ContactEventLog(double dt_s) : dt_s_(dt_s) {
  if (!(dt_s > 0.0))
    throw std::invalid_argument("ContactEventLog: dt_s " + std::to_string(dt_s) + " must be > 0");
}

void ContactEventLog::Add(double t_s, const CollisionResult& result) {
  if (!(t_s > last_t_s_))
    throw std::invalid_argument("ContactEventLog::Add: time " + std::to_string(t_s) +
                                " s does not follow " + std::to_string(last_t_s_) + " s");
  last_t_s_ = t_s;
  for (int tube = 0; tube < kTubes; ++tube) {
    const CapsuleContact* deepest = nullptr;
    for (const CapsuleContact& c : result.contacts)
      if (static_cast<int>(c.tube) == tube &&
          (deepest == nullptr || c.penetration_m > deepest->penetration_m))
        deepest = &c;
    ContactEvent& ev = current_[tube];
    if (deepest != nullptr) {
      if (!open_[tube]) {
        ev = ContactEvent{};
        ev.tube = static_cast<CollisionTube>(tube);
        ev.start_s = t_s;
        ev.max_depth_m = -1.0;
        open_[tube] = true;
      }
      ev.end_s = t_s;
      ++ev.steps;
      ev.duration_s = ev.steps * dt_s_;
      if (deepest->penetration_m > ev.max_depth_m) {
        ev.max_depth_m = deepest->penetration_m;
        ev.p_W_max = deepest->p_W_contact;
        ev.s_at_max_m = deepest->s_m;
      }
    } else if (open_[tube]) {
      events_.push_back(ev);
      open_[tube] = false;
    }
  }
}

void ContactEventLog::Finish() {
  for (int tube = 0; tube < kTubes; ++tube) {
    if (open_[tube]) events_.push_back(current_[tube]);
    open_[tube] = false;
  }
}

int ContactEventLog::open_count() const {
  int n = 0;
  for (bool o : open_) n += o ? 1 : 0;
  return n;
}

std::string ContactEventLog::ToCsv() const {
  std::ostringstream s;
  s << "tube,start_s,end_s,duration_s,steps,max_depth_mm,x_mm,y_mm,z_mm,s_mm\n";
  char line[256];
  for (const ContactEvent& e : events_) {
    std::snprintf(line, sizeof line, "%s,%.6f,%.6f,%.6f,%d,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                  ToString(e.tube).c_str(), e.start_s, e.end_s, e.duration_s, e.steps,
                  e.max_depth_m * 1e3, e.p_W_max.x() * 1e3, e.p_W_max.y() * 1e3,
                  e.p_W_max.z() * 1e3, e.s_at_max_m * 1e3);
    s << line;
  }
  return s.str();
}

void ContactEventLog::WriteCsv(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::invalid_argument("ContactEventLog::WriteCsv: cannot write '" + path + "'");
  f << ToCsv();
  if (!f) throw std::invalid_argument("ContactEventLog::WriteCsv: write to '" + path + "' failed");
}

}  // namespace ctcr::engine
