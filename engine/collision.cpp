#include "engine/collision.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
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
// Floor on the SDF sampling step along an axis, so a zero radius cannot ask
// for unbounded samples.
constexpr double kMinAxisStep = 1e-6;  // m

// The mesh's chords may sit closer than the true surface by their sag (a few um
// at 0.5 mm cells), and the sampled axis minimum may exceed the true one by its
// sampling error (far less); this margin covers both, widely. A capsule whose
// SDF bound clears the surface by more cannot touch the mesh.
constexpr double kMeshSlack = 50e-6;  // m

// Pose of an FCL capsule (axis = local z, centred) spanning a..b.
fcl::Transform3d CapsulePose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = 0.5 * (a + b);
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized())
                   .toRotationMatrix();
  return X;
}

// Least SDF along the segment a..b (frame P): dense samples, then a
// golden-section search between the best sample's neighbours.
struct AxisMinimum {
  double t = 0.0;    // in [0, 1]
  double sdf = 0.0;  // m
};
AxisMinimum MinimiseAlongAxis(const PhantomSdf& sdf, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, double step_m) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / step_m)));
  auto f = [&](double t) { return sdf(a + t * (b - a)); };
  AxisMinimum best{0.0, f(0.0)};
  int best_k = 0;
  for (int k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    const double v = f(t);
    if (v < best.sdf) best = {t, v}, best_k = k;
  }
  if (n == 1 && len == 0.0) return best;
  double lo = std::max(0, best_k - 1) / static_cast<double>(n);
  double hi = std::min(n, best_k + 1) / static_cast<double>(n);
  constexpr double kInvPhi = 0.6180339887498949;
  constexpr int kIterations = 40;  // bracket shrinks by 0.618^40 ~ 4e-9
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < kIterations; ++i) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - kInvPhi * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + kInvPhi * (hi - lo), f2 = f(x2);
    }
  }
  const double t = 0.5 * (lo + hi);
  const double v = f(t);
  if (v < best.sdf) best = {t, v};
  return best;
}

// Unit SDF gradient by central differences (1 um: below every feature).
Eigen::Vector3d SdfGradient(const PhantomSdf& sdf, const Eigen::Vector3d& p) {
  constexpr double kStep = 1e-6;  // m
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = kStep;
    g[i] = (sdf(p + e) - sdf(p - e)) / (2.0 * kStep);
  }
  const double n = g.norm();
  return n > 0.0 ? Eigen::Vector3d(g / n) : Eigen::Vector3d::UnitZ();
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

PhantomCollider::PhantomCollider(const scenes::Phantom& phantom, double mesh_cell_m)
    : PhantomCollider(phantom.Mesh(mesh_cell_m),
                      [phantom](const Eigen::Vector3d& p_P) { return phantom.SignedDistance(p_P); }) {}

PhantomCollider::PhantomCollider(const scenes::TriangleMesh& mesh_P, PhantomSdf sdf_P)
    : impl_(new Impl), sdf_P_(std::move(sdf_P)) {
  if (mesh_P.triangles.empty() || mesh_P.vertices.empty())
    throw std::invalid_argument("PhantomCollider: the phantom mesh is empty");
  if (!sdf_P_) throw std::invalid_argument("PhantomCollider: the phantom SDF is missing");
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
  const Eigen::Isometry3d X_P_W = X_W_phantom_.inverse();
  // FCL objects only for the capsules a mesh query needs (building one fits its
  // bounding volume, a few microseconds each).
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> shapes(body.size());
  auto shape_of = [&](std::size_t i) -> fcl::CollisionObjectd* {
    if (!shapes[i]) {
      const TubeCapsule& c = body[i];
      const double len = (c.p_W_b - c.p_W_a).norm();
      if (len < kMinCapsuleLength) {
        fcl::Transform3d X = fcl::Transform3d::Identity();
        X.translation() = 0.5 * (c.p_W_a + c.p_W_b);
        shapes[i] = std::make_unique<fcl::CollisionObjectd>(
            std::make_shared<fcl::Sphered>(c.radius_m), X);
      } else {
        shapes[i] = std::make_unique<fcl::CollisionObjectd>(
            std::make_shared<fcl::Capsuled>(c.radius_m, len), CapsulePose(c.p_W_a, c.p_W_b));
      }
      shapes[i]->computeAABB();
    }
    return shapes[i].get();
  };
  // Per capsule, least SDF on the axis minus the radius: a lower bound on its
  // clearance (the SDF never overestimates), used to skip distance queries.
  std::vector<double> lower_bound(body.size());
  for (std::size_t i = 0; i < body.size(); ++i) {
    const TubeCapsule& c = body[i];
    const Eigen::Vector3d p_P_a = X_P_W * c.p_W_a, p_P_b = X_P_W * c.p_W_b;
    const double step = std::max(request.axis_sample_radii * c.radius_m, kMinAxisStep);
    const AxisMinimum m = MinimiseAlongAxis(sdf_P_, p_P_a, p_P_b, step);
    lower_bound[i] = m.sdf - c.radius_m;
    if (request.contact_margin_m > 0.0 && lower_bound[i] <= request.contact_margin_m) {
      CapsuleProximity near;
      near.capsule_index = static_cast<int>(i);
      near.tube = c.tube;
      near.s_m = c.s0_m + m.t * (c.s1_m - c.s0_m);
      near.gap_m = lower_bound[i];
      const Eigen::Vector3d p_P_axis = p_P_a + m.t * (p_P_b - p_P_a);
      near.p_W_axis = X_W_phantom_ * p_P_axis;
      near.n_W = X_W_phantom_.linear() * SdfGradient(sdf_P_, p_P_axis);
      result.near.push_back(near);
    }
    // Contact flag from the mesh (what every other consumer sees), or from the
    // SDF when the whole axis sits in the solid and touches no triangle. Most
    // capsules are far from the surface; their mesh query is skipped.
    if (lower_bound[i] > kMeshSlack) continue;
    fcl::CollisionRequestd creq(1, /*enable_contact=*/false);
    fcl::CollisionResultd cres;
    fcl::collide(impl_->object.get(), shape_of(i), creq, cres);
    if (!cres.isCollision() && m.sdf >= 0.0) continue;
    CapsuleContact contact;
    contact.capsule_index = static_cast<int>(i);
    contact.tube = c.tube;
    contact.penetration_m = std::max(0.0, c.radius_m - m.sdf);
    const Eigen::Vector3d p_P_axis = p_P_a + m.t * (p_P_b - p_P_a);
    contact.p_W_contact = X_W_phantom_ * (p_P_axis - m.sdf * SdfGradient(sdf_P_, p_P_axis));
    contact.s_m = c.s0_m + m.t * (c.s1_m - c.s0_m);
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
  // FCL distance against a ~200k-triangle mesh costs milliseconds, so query
  // capsules in order of their SDF lower bound and stop once no remaining one
  // can beat the best distance found (within kMeshSlack).
  std::vector<std::size_t> order(body.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return lower_bound[a] < lower_bound[b]; });
  for (std::size_t i : order) {
    if (lower_bound[i] - kMeshSlack > result.min_clearance_m) break;
    fcl::DistanceRequestd dreq;
    dreq.enable_nearest_points = false;  // FCL 0.7 returns them in the wrong order/frame
    fcl::DistanceResultd dres;
    fcl::distance(impl_->object.get(), shape_of(i), dreq, dres);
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
    double force_N = 0.0;
    for (const CapsuleContact& c : result.contacts) {
      if (static_cast<int>(c.tube) != tube) continue;
      force_N += c.force_N;
      if (deepest == nullptr || c.penetration_m > deepest->penetration_m) deepest = &c;
    }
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
      ev.peak_force_N = std::max(ev.peak_force_N, force_N);
      ev.impulse_N_s += force_N * dt_s_;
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
  s << "tube,start_s,end_s,duration_s,steps,max_depth_mm,x_mm,y_mm,z_mm,s_mm,peak_force_N,impulse_N_s\n";
  char line[256];
  for (const ContactEvent& e : events_) {
    std::snprintf(line, sizeof line, "%s,%.6f,%.6f,%.6f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f,%.8f\n",
                  ToString(e.tube).c_str(), e.start_s, e.end_s, e.duration_s, e.steps,
                  e.max_depth_m * 1e3, e.p_W_max.x() * 1e3, e.p_W_max.y() * 1e3,
                  e.p_W_max.z() * 1e3, e.s_at_max_m * 1e3, e.peak_force_N, e.impulse_N_s);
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
