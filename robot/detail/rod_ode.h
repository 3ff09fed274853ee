#pragma once
// Internal to ctcr::robot: the rod's differential equations in the untwisted
// (Bishop) backbone frame, unloaded and under point forces, with their RK4 step.

#include <Eigen/Geometry>
#include <cmath>

#include "robot/detail/shooting.h"

namespace ctcr::robot::detail {

// State: p (0-2), R column-major (3-11), psi (12-14), uz (15-17); loaded adds
// the internal moment m in the base frame (18-20), N m.
inline constexpr int kUnloadedStateSize = 18;
inline constexpr int kLoadedStateSize = 21;

template <bool kLoaded>
inline constexpr int kStateSize = kLoaded ? kLoadedStateSize : kUnloadedStateSize;

/// x' at x on segment g. Loaded: `n_B` is the internal force on the segment
/// (the sum of the point forces distal to it), N; it bends the rod through
/// m' = -p' x n and u_xy += (R^T m)_xy / sum EI (Rucker, Jones, Webster 2010).
template <bool kLoaded>
inline void Deriv(const Segment& g, const double* n_B, const double* x, double* dx) {
  double c[3] = {0, 0, 0}, s[3] = {0, 0, 0};
  double ux = 0.0, uy = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (g.curved >> i & 1u) {
      c[i] = std::cos(x[12 + i]);
      s[i] = std::sin(x[12 + i]);
      ux -= g.a[i] * s[i];
      uy += g.a[i] * c[i];
    }
  }
  if constexpr (kLoaded) {
    ux += g.inv_EI_sum * (x[3] * x[18] + x[4] * x[19] + x[5] * x[20]);
    uy += g.inv_EI_sum * (x[6] * x[18] + x[7] * x[19] + x[8] * x[20]);
    // m' = -t x n, t = R e_z.
    dx[18] = -(x[10] * n_B[2] - x[11] * n_B[1]);
    dx[19] = -(x[11] * n_B[0] - x[9] * n_B[2]);
    dx[20] = -(x[9] * n_B[1] - x[10] * n_B[0]);
  }
  for (int k = 0; k < 3; ++k) {
    dx[k] = x[9 + k];
    dx[3 + k] = -uy * x[9 + k];
    dx[6 + k] = ux * x[9 + k];
    dx[9 + k] = uy * x[3 + k] - ux * x[6 + k];
  }
  for (int i = 0; i < 3; ++i) {
    dx[12 + i] = (g.present >> i & 1u) ? x[15 + i] : 0.0;
    dx[15 + i] = (g.curved >> i & 1u) ? g.b[i] * (c[i] * ux + s[i] * uy) : 0.0;
  }
}

template <bool kLoaded>
inline void Rk4(const Segment& g, const double* n_B, double h, double* x) {
  constexpr int kN = kStateSize<kLoaded>;
  double k1[kN], k2[kN], k3[kN], k4[kN], t[kN];
  Deriv<kLoaded>(g, n_B, x, k1);
  for (int i = 0; i < kN; ++i) t[i] = x[i] + 0.5 * h * k1[i];
  Deriv<kLoaded>(g, n_B, t, k2);
  for (int i = 0; i < kN; ++i) t[i] = x[i] + 0.5 * h * k2[i];
  Deriv<kLoaded>(g, n_B, t, k3);
  for (int i = 0; i < kN; ++i) t[i] = x[i] + h * k3[i];
  Deriv<kLoaded>(g, n_B, t, k4);
  const double h6 = h / 6.0;
  for (int i = 0; i < kN; ++i) x[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/// The inner tube's material frame at the state x (its twist psi_0 from the
/// Bishop frame), re-orthonormalised: RK4 leaves ~1e-7 of non-orthonormality
/// after a 25 mm step, whose variation with q would leak into finite-difference
/// angular velocities.
inline Eigen::Matrix3d InnerTipFrame(const double* x) {
  const Eigen::Map<const Eigen::Matrix3d> R(x + 3);
  const double c = std::cos(x[12]), s = std::sin(x[12]);
  Eigen::Matrix3d R_tip;
  R_tip.col(0) = c * R.col(0) + s * R.col(1);
  R_tip.col(1) = -s * R.col(0) + c * R.col(1);
  R_tip.col(2) = R.col(2);
  return Eigen::Quaterniond(R_tip).normalized().toRotationMatrix();
}

}  // namespace ctcr::robot::detail
