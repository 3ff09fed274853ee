#pragma once
// SPH kernels with compact support h (the support radius, not the smoothing length).

#include <cmath>
#include <numbers>

namespace ctcr::fluid {

/// Cubic spline (Monaghan 1992) in 3D, support radius h.
struct CubicKernel {
  double h = 1.0;
  double k = 0.0, l = 0.0;  // normalisation of W and of dW/dr
  explicit CubicKernel(double support = 1.0) : h(support) {
    const double h3 = h * h * h;
    k = 8.0 / (std::numbers::pi * h3);
    l = 48.0 / (std::numbers::pi * h3);
  }
  double W(double r) const {
    const double q = r / h;
    if (q >= 1.0) return 0.0;
    if (q <= 0.5) return k * (6.0 * q * q * (q - 1.0) + 1.0);
    const double f = 1.0 - q;
    return k * 2.0 * f * f * f;
  }
  /// dW/dr (<= 0).
  double dW(double r) const {
    const double q = r / h;
    if (q >= 1.0 || r <= 0.0) return 0.0;
    if (q <= 0.5) return l / h * q * (3.0 * q - 2.0);
    const double f = 1.0 - q;
    return -l / h * f * f;
  }
};

/// Akinci et al. 2013 cohesion spline C(r), support h.
inline double CohesionKernel(double r, double h) {
  if (r >= h || r <= 0.0) return 0.0;
  const double c = 32.0 / (std::numbers::pi * std::pow(h, 9));
  const double a = (h - r) * (h - r) * (h - r) * r * r * r;
  if (2.0 * r > h) return c * a;
  return c * (2.0 * a - std::pow(h, 6) / 64.0);
}

}  // namespace ctcr::fluid
