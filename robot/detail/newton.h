#pragma once
// Internal to ctcr::robot: the chord-Newton iteration that both shooting
// problems (unloaded: 3 base torsions; loaded: plus the base moment) share.

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace ctcr::robot::detail {

/// Which buffer an evaluation writes: the accepted iterate, a line-search
/// trial (kept for AcceptTrial), or a finite-difference probe (discarded).
enum class EvalSlot { kAccepted, kTrial, kProbe };

template <int N>
struct NewtonOutcome {
  Eigen::Matrix<double, N, 1> x;
  Eigen::Matrix<double, N, N> J;  // d(residual)/dx, the chord Jacobian
  bool have_J = false;
  int iterations = 0;
  double residual = 0.0;  // max |r|
  long evaluations = 0;
};

/// Newton on r(x) = 0 with a forward-difference Jacobian (step 1e-6 max(1, |x_k|)),
/// backtracking, and the last Jacobian reused as a chord while it contracts by 4x.
/// `problem` provides `Vec Eval(const Vec& x, EvalSlot)` and `void AcceptTrial()`.
/// On entry the problem's accepted buffer is not yet evaluated at x.
template <int N, class Problem>
NewtonOutcome<N> ChordNewton(Problem& problem, Eigen::Matrix<double, N, 1> x,
                             Eigen::Matrix<double, N, N> J, bool have_J, double tol,
                             int max_iterations) {
  using Vec = Eigen::Matrix<double, N, 1>;
  NewtonOutcome<N> out;
  bool fresh_J = false;
  long n_eval = 0;
  Vec r = problem.Eval(x, EvalSlot::kAccepted);
  ++n_eval;
  double rn = r.cwiseAbs().maxCoeff();
  int it = 0;
  while (!(rn <= tol) && it < max_iterations) {
    if (!have_J) {
      for (int k = 0; k < N; ++k) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
        Vec xk = x;
        xk[k] += h;
        const Vec rk = problem.Eval(xk, EvalSlot::kProbe);
        ++n_eval;
        J.col(k) = (rk - r) / h;
      }
      have_J = fresh_J = true;
    }
    ++it;
    const Vec dx = -J.partialPivLu().solve(r);
    bool accepted = false;
    double lambda = 1.0;
    Vec rt = r;
    double rn_t = rn;
    for (int ls = 0; ls < 8 && dx.allFinite(); ++ls, lambda *= 0.5) {
      rt = problem.Eval(x + lambda * dx, EvalSlot::kTrial);
      ++n_eval;
      rn_t = rt.cwiseAbs().maxCoeff();
      if (rn_t < rn) {
        accepted = true;
        break;
      }
      if (!fresh_J) break;  // a stale chord Jacobian: refresh it before line-searching
    }
    if (!accepted) {
      if (fresh_J) break;  // Newton with a fresh Jacobian cannot make progress
      have_J = false;
      continue;
    }
    // A chord step that contracts slowly means the Jacobian is stale.
    if (!fresh_J && rn_t > 0.25 * rn) have_J = false;
    fresh_J = false;
    x += lambda * dx;
    r = rt;
    rn = rn_t;
    problem.AcceptTrial();
  }
  out.x = x;
  out.J = J;
  out.have_J = have_J;
  out.iterations = it;
  out.residual = rn;
  out.evaluations = n_eval;
  return out;
}

}  // namespace ctcr::robot::detail
