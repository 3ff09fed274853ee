#include "scenes/phantom.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "scenes/mesher.h"

namespace ctcr::scenes {
namespace {

constexpr double kMm = 1e-3;  // m per mm

Eigen::Vector3d Mm(const std::array<double, 3>& v) { return {v[0] * kMm, v[1] * kMm, v[2] * kMm}; }

// Exact SDF of an axis-aligned box of half extents h centred at the origin.
double BoxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

std::string Fmt(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// Axis-aligned bounds of one cavity primitive, mm.
void CavityBounds(const CavitySpec& c, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  if (c.shape == "sphere") {
    const Eigen::Vector3d m(c.center_mm[0], c.center_mm[1], c.center_mm[2]);
    *lo = m.array() - c.radius_mm;
    *hi = m.array() + c.radius_mm;
  } else if (c.shape == "capsule") {
    const Eigen::Vector3d a(c.a_mm[0], c.a_mm[1], c.a_mm[2]), b(c.b_mm[0], c.b_mm[1], c.b_mm[2]);
    *lo = a.cwiseMin(b).array() - c.radius_mm;
    *hi = a.cwiseMax(b).array() + c.radius_mm;
  } else {
    const double th = c.yaw_deg * std::numbers::pi / 180.0;
    const double ct = std::abs(std::cos(th)), st = std::abs(std::sin(th));
    const double hx = c.half_extents_mm[0], hy = c.half_extents_mm[1];
    const Eigen::Vector3d m(c.center_mm[0], c.center_mm[1], c.center_mm[2]);
    const Eigen::Vector3d h(ct * hx + st * hy, st * hx + ct * hy, c.half_extents_mm[2]);
    *lo = m - h;
    *hi = m + h;
  }
}

}  // namespace

std::string CavitySpec::Check() const {
  if (shape == "rounded_box") {
    const double m = std::min({half_extents_mm[0], half_extents_mm[1], half_extents_mm[2]});
    if (rounding_mm > m)
      return "rounding_mm " + Fmt(rounding_mm) + " exceeds the smallest half extent " + Fmt(m);
  }
  return "";
}

std::string PhantomSpec::Check() const {
  if (cavities.empty()) return "cavities: at least one cavity is needed";
  const double half = 0.5 * cube_size_mm;
  for (std::size_t i = 0; i < cavities.size(); ++i) {
    Eigen::Vector3d lo, hi;
    CavityBounds(cavities[i], &lo, &hi);
    const std::string at = "cavities[" + std::to_string(i) + "] (" + cavities[i].shape + ")";
    if (lo.x() < -half + min_wall_mm || hi.x() > half - min_wall_mm ||
        lo.y() < -half + min_wall_mm || hi.y() > half - min_wall_mm)
      return at + " reaches x/y [" + Fmt(lo.x()) + ", " + Fmt(hi.x()) + "] x [" + Fmt(lo.y()) +
             ", " + Fmt(hi.y()) + "] mm, beyond the cube's sides less min_wall_mm (+-" +
             Fmt(half - min_wall_mm) + ")";
    if (lo.z() < -cube_size_mm + min_wall_mm)
      return at + " reaches z = " + Fmt(lo.z()) + " mm, below the floor limit " +
             Fmt(-cube_size_mm + min_wall_mm);
    if (lo.z() >= 0.0) return at + " lies wholly above the top face (z >= 0)";
  }
  return "";
}

double Phantom::Primitive::Distance(const Eigen::Vector3d& p) const {
  if (shape == Shape::kSphere) return (p - c).norm() - r;
  if (shape == Shape::kCapsule) {
    const Eigen::Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - a - t * ab).norm() - r;
  }
  // rounded_box: rotate into the box frame (yaw about +z), exact rounded-box SDF.
  const Eigen::Vector3d d = p - c;
  const Eigen::Vector3d q(cos_yaw * d.x() + sin_yaw * d.y(), -sin_yaw * d.x() + cos_yaw * d.y(),
                          d.z());
  return BoxDistance(q, core) - r;
}

Phantom::Phantom(const PhantomSpec& spec) : spec_(spec), size_m_(spec.cube_size_mm * kMm) {
  std::string err = spec.Check();
  for (std::size_t i = 0; err.empty() && i < spec.cavities.size(); ++i) {
    err = spec.cavities[i].Check();
    if (!err.empty()) err = "cavities[" + std::to_string(i) + "]: " + err;
  }
  if (!err.empty()) throw std::invalid_argument("PhantomSpec: " + err);
  for (const CavitySpec& cs : spec.cavities) {
    Primitive p;
    p.shape = cs.shape == "sphere"    ? Primitive::Shape::kSphere
              : cs.shape == "capsule" ? Primitive::Shape::kCapsule
                                      : Primitive::Shape::kRoundedBox;
    p.c = Mm(cs.center_mm);
    p.a = Mm(cs.a_mm);
    p.b = Mm(cs.b_mm);
    if (cs.shape == "rounded_box") {
      p.r = cs.rounding_mm * kMm;
      p.core = Mm(cs.half_extents_mm).array() - p.r;
      const double th = cs.yaw_deg * std::numbers::pi / 180.0;
      p.cos_yaw = std::cos(th);
      p.sin_yaw = std::sin(th);
    } else {
      p.r = cs.radius_mm * kMm;
    }
    prims_.push_back(p);
  }
}

double Phantom::CavityDistance(const Eigen::Vector3d& p_P) const {
  double d = std::numeric_limits<double>::infinity();
  for (const Primitive& p : prims_) d = std::min(d, p.Distance(p_P));
  return d;
}

double Phantom::SignedDistance(const Eigen::Vector3d& p_P) const {
  // Solid = cube minus cavities: max(d_cube, -d_cavities).
  const double h = 0.5 * size_m_;
  const double d_cube = BoxDistance(p_P - Eigen::Vector3d(0.0, 0.0, -h), Eigen::Vector3d(h, h, h));
  return std::max(d_cube, -CavityDistance(p_P));
}

Eigen::Vector3d Phantom::Gradient(const Eigen::Vector3d& p_P) const {
  // Central differences; 1 um is far below every feature (>= 0.1 mm) and far
  // above the round-off of a metre-scale double.
  constexpr double kStep = 1e-6;  // m
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = kStep;
    g[i] = (SignedDistance(p_P + e) - SignedDistance(p_P - e)) / (2.0 * kStep);
  }
  const double n = g.norm();
  return n > 0.0 ? Eigen::Vector3d(g / n) : Eigen::Vector3d::UnitZ();
}

bool Phantom::InCavity(const Eigen::Vector3d& p_P) const {
  const double h = 0.5 * size_m_;
  return p_P.z() < 0.0 && p_P.z() > -size_m_ && std::abs(p_P.x()) < h && std::abs(p_P.y()) < h &&
         CavityDistance(p_P) < 0.0;
}

Aabb Phantom::BodyAabb() const {
  const double h = 0.5 * size_m_;
  return {Eigen::Vector3d(-h, -h, -size_m_), Eigen::Vector3d(h, h, 0.0)};
}

Aabb Phantom::CavityAabb() const {
  Aabb box{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
           Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  for (const CavitySpec& c : spec_.cavities) {
    Eigen::Vector3d lo, hi;
    CavityBounds(c, &lo, &hi);
    box.lo = box.lo.cwiseMin(lo * kMm);
    box.hi = box.hi.cwiseMax(hi * kMm);
  }
  const Aabb body = BodyAabb();
  box.lo = box.lo.cwiseMax(body.lo);
  box.hi = box.hi.cwiseMin(body.hi);
  return box;
}

TriangleMesh Phantom::Mesh(double cell_m) const {
  if (!(cell_m >= size_m_ / 2000.0 && cell_m <= size_m_ / 4.0))
    throw std::invalid_argument("Phantom::Mesh: cell_m " + std::to_string(cell_m) +
                                " is out of range [" + std::to_string(size_m_ / 2000.0) + ", " +
                                std::to_string(size_m_ / 4.0) + "] m");
  Aabb box = BodyAabb();
  return MeshFromSdf([this](const Eigen::Vector3d& p) { return SignedDistance(p); }, box.lo,
                     box.hi, cell_m);
}

}  // namespace ctcr::scenes
