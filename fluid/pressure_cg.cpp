// Jacobi-preconditioned conjugate gradients on the symmetric pressure operator
// (wall_c_ = 1): M dq = b on the active set, from PressureRhs's start (r = b, z = P^-1 r,
// p = z, and the reductions it left in the partials). Stops at the mean positive
// residual (the mean compression) within tol after at least min_solver_iterations, at
// max_solver_iterations, or on a breakdown (r.z or p.Ap not positive).

#include <algorithm>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

int Solver::SolveCg(double dt, double tol, double* res_out) {
  Workspace& w = *w_;
  const int64_t n = N();
  const int64_t chunks = Chunks();
  std::vector<double>& r = w.r;
  std::vector<double>& z = w.z;
  std::vector<double>& pv = w.pv;
  std::vector<double>& Ap = w.Ap;
  // Mean compression (positive residual) / rho0.
  auto mean_compression = [&](double sum_rpos) { return sum_rpos * dt * dt / (double(n) * rho0_); };
  double rz = SumPartials(chunks);
  double res = mean_compression(SumPartials(chunks, chunks));
  int it = 0;
  for (; it < p_.max_solver_iterations; ++it) {
    if (res <= tol && it >= p_.min_solver_iterations) break;
    if (rz <= 0.0) break;
    // Ap = M p (J^T, then J on the active set), with p.Ap in the same pass.
    w.partial.assign(2 * chunks, 0.0);
    Apply(pv, Ap, [&](int64_t i0, int64_t i1, int64_t ch) {
      double pap = 0.0;
      for (int64_t i = i0; i < i1; ++i) pap += pv[i] * Ap[i];
      w.partial[ch] = pap;
    });
    const double pAp = SumPartials(chunks);
    if (!(pAp > 0.0)) break;
    const double alpha = rz / pAp;
    For([&](int64_t i0, int64_t i1, int64_t ch) {
      double rz_c = 0.0, rpos = 0.0;
      for (int64_t i = i0; i < i1; ++i) {
        w.dq[i] += alpha * pv[i];
        r[i] -= alpha * Ap[i];
        z[i] = r[i] * w.inv_diag[i];
        rz_c += r[i] * z[i];
        rpos += std::max(r[i], 0.0);
      }
      w.partial[ch] = rz_c;
      w.partial[chunks + ch] = rpos;
    });
    const double rz_new = SumPartials(chunks);
    res = mean_compression(SumPartials(chunks, chunks));
    const double beta = rz_new / rz;
    rz = rz_new;
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) pv[i] = z[i] + beta * pv[i];
    });
  }
  *res_out = res;
  return it;
}

}  // namespace ctcr::fluid::detail
