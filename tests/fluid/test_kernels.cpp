#include "fluid/kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fluid/fluid.h"

namespace ctcr::fluid {
namespace {

// Midpoint quadrature of W over a ball on a 200^3 grid: error ~1e-4.
constexpr double kNormTol = 2e-3;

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
  // Central difference of step e = 1e-6 h: truncation e^2 |W'''| / 6 ~ 1e-11 and round-off
  // eps |W| / e ~ 1e-9 of l / h, the scale of dW; each r is off the pieces' seam at h/2.
  constexpr double kFdTol = 1e-7;  // relative to l / h
  for (double h : {1.0, 0.7e-3}) {
    const CubicKernel k(h);
    const double e = 1e-6 * h;
    for (double q : {0.05, 0.1, 0.3, 0.49, 0.51, 0.7, 0.9, 0.99}) {
      const double r = q * h;
      const double fd = (k.W(r + e) - k.W(r - e)) / (2 * e);
      EXPECT_NEAR(k.dW(r), fd, kFdTol * k.l / h) << "h = " << h << ", r = " << r;
    }
  }
}

// The continuum identity -1/3 int r W'(r) dV = 1 (model.cpp, the reported pressure): radial
// midpoint quadrature with 20,000 points, error ~1e-8.
TEST(CubicKernel, GradientMomentIsOneInTheContinuum) {
  constexpr double kMomentTol = 1e-6;
  const CubicKernel k(0.7);
  const int n = 20000;
  double acc = 0.0;
  for (int q = 0; q < n; ++q) {
    const double r = (q + 0.5) * k.h / n;
    acc += -4.0 * std::numbers::pi * r * r * r * k.dW(r) * k.h / n / 3.0;
  }
  EXPECT_NEAR(acc, 1.0, kMomentTol);
}

// On a cubic lattice of spacing s with h = 2 s, -sum_j V x_ij (x) grad W_ij (V = s^3) is
// c I with the lattice's c = 1.02 that model.cpp quotes beside the reported pressure (the
// continuum's is 1, above). A wrong gradient (a factor, the sign, one piece's slope) moves
// c or breaks the isotropy; the plain gradient sum over a symmetric lattice vanishes for
// any radial dW, so it could not tell.
TEST(CubicKernel, LatticeGradientMomentIsTheQuotedConsistency) {
  constexpr double kLatticeC = 1.02;
  constexpr double kLatticeCTol = 5e-3;  // the quoted value's two decimals (it is 1.02004)
  constexpr double kOffDiagTol = 1e-12;  // round-off of a sum of ~250 terms of order 1
  for (double s : {1.0, 5e-4}) {
    const double h = 2.0 * s;
    const CubicKernel k(h);
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j)
        for (int l = -3; l <= 3; ++l) {
          const Eigen::Vector3d x(i * s, j * s, l * s);  // x_i - x_j, x_i at the origin
          const double r = x.norm();
          if (r > 0 && r < h) moment -= s * s * s * x * (k.dW(r) * x / r).transpose();
        }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        if (a == b) EXPECT_NEAR(moment(a, b), kLatticeC, kLatticeCTol) << "s = " << s;
        else EXPECT_NEAR(moment(a, b), 0.0, kOffDiagTol) << "s = " << s;
      }
  }
}

// psi(d), the kernel's integral over the half space beyond a plane at distance d, read
// from the wall table against a midpoint quadrature of W over the ball's part beyond it
// (the grid's cell faces on the plane). The solid side, 1 - psi(-d), is the table's
// mirror by construction. Tolerance: the table's trapezoid rule and the 3D quadrature
// (~1e-4, as IntegratesToOne).
TEST(WallTables, VolumeFractionMatchesTheHalfSpaceIntegral) {
  constexpr double kPsiTol = 2e-3;
  const FluidModel m(BloodParams());
  const FluidModel::VolumeFractionTable table = m.wall_volume_table();
  const std::vector<double>& t = table.psi;
  const double h = m.support_radius_m();
  const CubicKernel k(h);
  const int n = 100;
  const double dx = h / n;
  const int cuts[] = {0, 25, 50, 75};  // d = 0, h/4, h/2, 3h/4, in cells
  double psi[4] = {0, 0, 0, 0};
  for (int i = -n; i < n; ++i)
    for (int j = -n; j < n; ++j)
      for (int l = 0; l < n; ++l) {
        const double r = dx * std::sqrt((i + 0.5) * (i + 0.5) + (j + 0.5) * (j + 0.5) + (l + 0.5) * (l + 0.5));
        const double w = k.W(r) * dx * dx * dx;
        for (int c = 0; c < 4; ++c)
          if (l >= cuts[c]) psi[c] += w;
      }
  for (int c = 0; c < 4; ++c) {
    const double d = cuts[c] * dx;
    const double u = (d - table.d0_m) / table.step_m;
    const size_t at = static_cast<size_t>(std::lround(u));
    ASSERT_NEAR(u, double(at), 1e-6) << "d = " << d << " lies on a table sample";
    EXPECT_NEAR(t[at], psi[c], kPsiTol) << "d = " << d;
  }
  for (size_t i = 1; i < t.size(); ++i) EXPECT_LE(t[i], t[i - 1] + 1e-12);
}

}  // namespace
}  // namespace ctcr::fluid
