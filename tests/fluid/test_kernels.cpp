#include "fluid/kernels.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fluid/fluid.h"

namespace ctcr::fluid {
namespace {

// Midpoint quadrature of W over a ball on a 200^3 grid: error ~1e-4.
constexpr double kNormTol = 2e-3;
constexpr double kGradSumTol = 1e-9;  // round-off of a symmetric lattice sum

TEST(CubicKernel, IntegratesToOne) {
  const CubicKernel k(0.7);
  const int n = 100;
  const double dx = k.h / n;
  double acc = 0.0;
  for (int i = -n; i < n; ++i)
    for (int j = -n; j < n; ++j)
      for (int l = -n; l < n; ++l) {
        const double r = dx * std::sqrt((i + 0.5) * (i + 0.5) + (j + 0.5) * (j + 0.5) + (l + 0.5) * (l + 0.5));
        acc += k.W(r) * dx * dx * dx;
      }
  EXPECT_NEAR(acc, 1.0, kNormTol);
}

TEST(CubicKernel, DerivativeMatchesFiniteDifference) {
  const CubicKernel k(1.0);
  constexpr double kFdTol = 1e-5;  // central difference, step 1e-6, smooth pieces
  for (double r : {0.1, 0.3, 0.49, 0.51, 0.7, 0.95}) {
    const double fd = (k.W(r + 1e-6) - k.W(r - 1e-6)) / 2e-6;
    EXPECT_NEAR(k.dW(r), fd, kFdTol * k.k * 10) << "r = " << r;
  }
}

TEST(CubicKernel, GradientSumVanishesOnLattice) {
  const double s = 1.0, h = 2.0 * s;
  const CubicKernel k(h);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int l = -3; l <= 3; ++l) {
        const Eigen::Vector3d x(i * s, j * s, l * s);
        const double r = x.norm();
        if (r > 0 && r < h) sum += k.dW(r) * x / r;
      }
  EXPECT_LT(sum.norm(), kGradSumTol);
}

TEST(WallTables, VolumeFractionIsHalfAtWallAndMonotone) {
  const FluidModel m(BloodParams());
  const auto& t = m.wall_volume_table_;
  constexpr double kHalfTol = 2e-3;  // trapezoid quadrature of the wall integral
  EXPECT_NEAR(t[t.size() / 2], 0.5, kHalfTol);
  EXPECT_NEAR(t.front(), 1.0, kHalfTol);
  EXPECT_NEAR(t.back(), 0.0, 1e-12);
  for (size_t i = 1; i < t.size(); ++i) EXPECT_LE(t[i], t[i - 1] + 1e-12);
}

}  // namespace
}  // namespace ctcr::fluid
