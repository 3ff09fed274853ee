#pragma once
// Least-squares fit of a damped oscillation y(t) = c + exp(-lambda t) (a cos wt + b sin wt)
// to a sampled signal: for a trial (w, lambda) the fit is linear in (c, a, b), so the
// search runs over two parameters only, a grid first and then a shrinking pattern around
// the best point. Used by drop_probe and the surface tension test to read a drop's
// frequency and damping from its quadrupole moment over many periods at once, which
// scatters far less than timing single extrema.

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <vector>

namespace ctcr::fluid::bench {

struct DampedCosine {
  double omega_rad_per_s = 0.0;  // damped angular frequency
  double lambda_per_s = 0.0;     // amplitude decay rate
  double amplitude = 0.0;        // sqrt(a^2 + b^2) at t = 0
  double offset = 0.0;           // c
  double rms_residual = std::numeric_limits<double>::infinity();
  /// Undamped frequency sqrt(w^2 + lambda^2): the one closed forms such as Rayleigh's give.
  double natural_omega() const { return std::hypot(omega_rad_per_s, lambda_per_s); }
};

namespace detail {
/// RMS residual of the best (c, a, b) for a given (w, lambda); fills `fit`.
inline double FitLinear(const std::vector<double>& t, const std::vector<double>& y, double w,
                        double lambda, DampedCosine* fit) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < t.size(); ++i) {
    const double e = std::exp(-lambda * t[i]);
    const Eigen::Vector3d f(1.0, e * std::cos(w * t[i]), e * std::sin(w * t[i]));
    A += f * f.transpose();
    rhs += f * y[i];
  }
  const Eigen::Vector3d x = A.ldlt().solve(rhs);
  double ss = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    const double e = std::exp(-lambda * t[i]);
    const double r = y[i] - (x[0] + e * (x[1] * std::cos(w * t[i]) + x[2] * std::sin(w * t[i])));
    ss += r * r;
  }
  const double rms = std::sqrt(ss / double(t.size()));
  if (fit) *fit = {w, lambda, std::hypot(x[1], x[2]), x[0], rms};
  return rms;
}
}  // namespace detail

/// Best fit with w in [omega_lo, omega_hi] and lambda in [0, lambda_hi]. The grid is fine
/// enough that the global minimum's basin is found for signals of at least two periods.
inline DampedCosine FitDampedCosine(const std::vector<double>& t_s, const std::vector<double>& y,
                                    double omega_lo, double omega_hi, double lambda_hi) {
  constexpr int kOmegaGrid = 200, kLambdaGrid = 16, kRefinements = 60;
  double best_w = omega_lo, best_l = 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kOmegaGrid; ++i)
    for (int j = 0; j <= kLambdaGrid; ++j) {
      const double w = omega_lo + (omega_hi - omega_lo) * i / kOmegaGrid;
      const double l = lambda_hi * j / kLambdaGrid;
      const double r = detail::FitLinear(t_s, y, w, l, nullptr);
      if (r < best) best = r, best_w = w, best_l = l;
    }
  double dw = (omega_hi - omega_lo) / kOmegaGrid, dl = lambda_hi / kLambdaGrid;
  for (int it = 0; it < kRefinements; ++it) {
    bool moved = false;
    for (const auto& [sw, sl] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const double w = best_w + sw * dw, l = std::max(0.0, best_l + sl * dl);
      const double r = detail::FitLinear(t_s, y, w, l, nullptr);
      if (r < best) best = r, best_w = w, best_l = l, moved = true;
    }
    if (!moved) dw *= 0.5, dl *= 0.5;
  }
  DampedCosine fit;
  detail::FitLinear(t_s, y, best_w, best_l, &fit);
  return fit;
}

}  // namespace ctcr::fluid::bench
