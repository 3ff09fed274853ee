// Cavity SDFs of shapes.h against closed-form distances (negative inside the solid).
#include "fluid/shapes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ctcr::fluid {
namespace {

constexpr double kDistTol = 1e-12;  // m: round-off of a few operations on centimetres

TEST(BowlSdf, IsTheSignedDistanceToTheBowl) {
  const double r = 0.013;
  const Eigen::Vector3d c(1e-3, -2e-3, 3e-3);
  const BowlSdf bowl{c, r};
  const double a = 1e-3;
  struct Case {
    Eigen::Vector3d q;  // from the rim circle's centre
    double d;           // closed-form signed distance
    const char* where;
  };
  const Case cases[] = {
      {{0, 0, -0.5 * r}, 0.5 * r, "in the cavity: to the sphere"},
      {{0, 0, 0}, r, "the rim circle's centre: to the rim and the sphere alike"},
      {{0.6 * r, 0, 0.8 * r}, std::hypot(0.4 * r, 0.8 * r), "above the opening: to the rim"},
      {{1.5 * r, 0, a}, a, "above the top face"},
      {{r + 2 * a, 0, -a}, -a, "just below the top face outside the rim: to the face"},
      {{0, 1.2 * r, -0.5 * r}, -0.3 * r, "in the solid, nearer the sphere (|q| = 1.3 r)"},
      {{0, 0, -1.5 * r}, -0.5 * r, "in the solid under the bowl: to the sphere"},
      {{1.5 * r, 0, 0}, 0.0, "on the top face"},
  };
  for (const Case& k : cases)
    EXPECT_NEAR(bowl(c + k.q), k.d, kDistTol) << k.where;
}

// A signed distance has unit gradient wherever it is smooth: central differences over a
// grid through the cavity, the solid and the air, skipping the kinks (the rim circle, the
// sphere's centre, the medial surfaces between the face and the sphere).
TEST(BowlSdf, HasUnitGradientAwayFromItsKinks) {
  const double r = 0.013, e = 1e-7;
  const BowlSdf bowl{Eigen::Vector3d::Zero(), r};
  constexpr double kGradTol = 1e-6;  // central difference of step 1e-7 m on smooth pieces
  int checked = 0;
  for (int i = -8; i <= 8; ++i)
    for (int k = -8; k <= 4; ++k) {
      const Eigen::Vector3d q(0.23 * r * i + 1e-4, 0.07 * r, 0.23 * r * k + 3e-4);
      const double rho = std::hypot(q.x(), q.y());
      // Off the kinks by 10 steps: rim, centre, and where |q| - r = -q.z below the face.
      if (std::hypot(rho - r, q.z()) < 1e-6 || q.norm() < 1e-6) continue;
      if (q.z() < 0 && q.norm() > r && std::abs(q.norm() - r + q.z()) < 1e-6) continue;
      Eigen::Vector3d g;
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector3d d = e * Eigen::Vector3d::Unit(a);
        g[a] = (bowl(q + d) - bowl(q - d)) / (2 * e);
      }
      EXPECT_NEAR(g.norm(), 1.0, kGradTol) << q.transpose();
      ++checked;
    }
  EXPECT_GT(checked, 200);
}

}  // namespace
}  // namespace ctcr::fluid
