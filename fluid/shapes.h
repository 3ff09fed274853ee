#pragma once
// Signed distance functions of simple cavities (tests, benchmarks, examples).
// Negative inside the solid, positive in the cavity or air.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace ctcr::fluid {

/// Closed (or open-topped) box cavity [lo, hi] in an infinitely thick solid.
struct BoxCavitySdf {
  Eigen::Vector3d lo, hi;  // m
  bool open_top = false;   // no lid at hi.z()
  double operator()(const Eigen::Vector3d& p) const {
    double d = std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y(),
                         p.z() - lo.z()});
    if (!open_top) d = std::min(d, hi.z() - p.z());
    return d;  // exact inside the cavity; a lower bound of depth outside
  }
};

/// Hemispherical bowl: sphere of radius r centred at c, solid below c.z outside the sphere.
/// Exact signed distance everywhere.
struct BowlSdf {
  Eigen::Vector3d c;  // m, centre of the rim circle
  double r;           // m
  double operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = p - c;
    // Below the top face: the solid is that half space less the ball, so the open space
    // is the ball together with the half space above; a solid point's depth is its
    // distance to the nearer of the two, min(|q| - r, -q.z). Inside the ball this is
    // r - |q| (its nearest solid point is radially out, below the top face too).
    if (q.z() <= 0.0) return std::max(r - q.norm(), q.z());
    const double rho = std::hypot(q.x(), q.y());
    if (rho >= r) return q.z();              // above the solid top face
    return std::hypot(r - rho, q.z());       // above the opening: distance to the rim
  }
};

}  // namespace ctcr::fluid
