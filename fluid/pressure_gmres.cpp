// Restarted GMRES with a right Jacobi preconditioner on A = J J_c^T: the mirrored
// wall pressure (wall_c_ != 1) is not the gradient of the wall volume, so A is
// unsymmetric and CG does not apply. Classical Gram-Schmidt (a second pass only
// where the new vector is nearly in the basis) keeps three passes per iteration;
// every reduction is summed per chunk, then over chunks in order. The stop
// test is the RMS residual (a bound on the mean positive one CG uses).

#include <algorithm>
#include <cmath>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

// One restart cycle's Krylov basis (Workspace::krylov) and small dense arrays.
struct GmresState {
  int m = 0;                 // Krylov vectors per cycle
  int64_t chunks = 0;
  double to_res = 0.0;       // residual norm -> the stop test's RMS compression
  std::vector<std::vector<double>>* V = nullptr;
  std::vector<double> H, cs, sn, g, y, h1, h2;
  // Slot k of every chunk's m + 2 reduction slots, chunks in order.
  double SumSlot(const std::vector<double>& partial, int k) const {
    double acc = 0.0;
    for (int64_t c = 0; c < chunks; ++c) acc += partial[size_t(c) * (m + 2) + k];
    return acc;
  }
};

int Solver::SolveGmres(double dt, double tol, double* res_out) {
  Workspace& w = *w_;
  const int64_t n = N();
  GmresState G;
  G.m = std::min(kGmresRestart, std::max(p_.max_solver_iterations, 1));
  G.chunks = Chunks();
  const int m = G.m;
  G.V = &w.krylov;
  auto& V = w.krylov;
  V.resize(m + 1);
  for (auto& v : V) v.resize(n);
  G.H.assign(size_t(m + 1) * m, 0.0);
  G.cs.resize(m); G.sn.resize(m); G.g.resize(m + 1); G.y.resize(m); G.h1.resize(m + 1); G.h2.resize(m + 1);
  G.to_res = dt * dt / (rho0_ * std::sqrt(double(n)));
  w.partial.assign(size_t(m + 2) * G.chunks, 0.0);
  // r = b (dq = 0); its norm.
  For([&](int64_t i0, int64_t i1, int64_t ch) {
    double s2 = 0.0;
    for (int64_t i = i0; i < i1; ++i) s2 += w.r[i] * w.r[i];
    w.partial[size_t(ch) * (m + 2)] = s2;
  });
  double beta = std::sqrt(G.SumSlot(w.partial, 0));
  double res = beta * G.to_res;
  int it = 0;
  bool done = false;
  while (!done) {
    if ((res <= tol && it >= p_.min_solver_iterations) || it >= p_.max_solver_iterations ||
        !(beta > 0.0))
      break;
    // v0 = r / beta, z = P^-1 v0.
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) {
        V[0][i] = w.r[i] / beta;
        w.z[i] = w.active[i] ? V[0][i] * w.inv_diag[i] : 0.0;
      }
    });
    std::fill(G.g.begin(), G.g.end(), 0.0);
    G.g[0] = beta;
    int j = 0;
    for (; j < m; ++j) {
      if ((res <= tol && it >= p_.min_solver_iterations) || it >= p_.max_solver_iterations) {
        done = true;
        break;
      }
      ++it;
      const double hn = GmresArnoldi(G, j);
      res = GmresRotate(G, j, hn);
      if (!(hn > 0.0)) {  // exact solution in the space (or breakdown)
        ++j;
        done = true;
        break;
      }
    }
    GmresUpdate(G, j);
    if (done || it >= p_.max_solver_iterations || res <= tol) break;
    beta = GmresRestart(G);
    res = beta * G.to_res;
  }
  *res_out = res;
  return it;
}

// Arnoldi step j: w = A z into Ap, orthogonalised against V_0..V_j into H's column j;
// V_{j+1} = w / |w| and the next z = P^-1 V_{j+1}. Returns |w| (0: w lies in the basis).
double Solver::GmresArnoldi(GmresState& G, int j) {
  Workspace& w = *w_;
  const int m = G.m;
  auto& V = *G.V;
  std::vector<double>& Ap = w.Ap;
  // w = A z into Ap, with h1 = V^T w and |w|^2.
  Apply(w.z, Ap, [&](int64_t i0, int64_t i1, int64_t ch) {
    double* acc = &w.partial[size_t(ch) * (m + 2)];
    for (int k = 0; k <= j + 1; ++k) acc[k] = 0.0;
    for (int64_t i = i0; i < i1; ++i) {
      const double a = Ap[i];
      for (int k = 0; k <= j; ++k) acc[k] += V[k][i] * a;
      acc[j + 1] += a * a;
    }
  });
  double w2 = G.SumSlot(w.partial, j + 1);
  const double w2_full = w2;
  for (int k = 0; k <= j; ++k) {
    G.h1[k] = G.SumSlot(w.partial, k);
    G.h2[k] = 0.0;
    w2 -= G.h1[k] * G.h1[k];
  }
  // One Gram-Schmidt pass, norm by Pythagoras, while w keeps >= 10% of its norm
  // outside the basis; else a second pass (CGS2) so the basis stays orthogonal.
  const bool reorth = !(w2 > 1e-2 * w2_full);
  if (reorth) {
    For([&](int64_t i0, int64_t i1, int64_t ch) {
      double* acc = &w.partial[size_t(ch) * (m + 2)];
      for (int k = 0; k <= j + 1; ++k) acc[k] = 0.0;
      for (int64_t i = i0; i < i1; ++i) {
        double a = Ap[i];
        for (int k = 0; k <= j; ++k) a -= G.h1[k] * V[k][i];
        Ap[i] = a;
        for (int k = 0; k <= j; ++k) acc[k] += V[k][i] * a;
        acc[j + 1] += a * a;
      }
    });
    w2 = G.SumSlot(w.partial, j + 1);
    for (int k = 0; k <= j; ++k) {
      G.h2[k] = G.SumSlot(w.partial, k);
      w2 -= G.h2[k] * G.h2[k];
    }
  }
  const double hn = std::sqrt(std::max(w2, 0.0));
  for (int k = 0; k <= j; ++k) G.H[size_t(k) * m + j] = G.h1[k] + G.h2[k];
  G.H[size_t(j + 1) * m + j] = hn;
  // v_{j+1} = (w - V h) / hn and the next z = P^-1 v_{j+1}.
  const std::vector<double>& hs = reorth ? G.h2 : G.h1;
  if (hn > 0.0)
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) {
        double a = Ap[i];
        for (int k = 0; k <= j; ++k) a -= hs[k] * V[k][i];
        V[j + 1][i] = a / hn;
        w.z[i] = w.active[i] ? V[j + 1][i] * w.inv_diag[i] : 0.0;
      }
    });
  return hn;
}

// Givens rotations keep H upper triangular; |g[j+1]| is the residual norm. Returns the
// stop test's residual.
double Solver::GmresRotate(GmresState& G, int j, double hn) {
  const int m = G.m;
  auto& H = G.H;
  for (int k = 0; k < j; ++k) {
    const double a = H[size_t(k) * m + j], c = H[size_t(k + 1) * m + j];
    H[size_t(k) * m + j] = G.cs[k] * a + G.sn[k] * c;
    H[size_t(k + 1) * m + j] = -G.sn[k] * a + G.cs[k] * c;
  }
  const double a = H[size_t(j) * m + j];
  const double den = std::hypot(a, hn);
  G.cs[j] = den > 0.0 ? a / den : 1.0;
  G.sn[j] = den > 0.0 ? hn / den : 0.0;
  H[size_t(j) * m + j] = den;
  H[size_t(j + 1) * m + j] = 0.0;
  G.g[j + 1] = -G.sn[j] * G.g[j];
  G.g[j] = G.cs[j] * G.g[j];
  return std::abs(G.g[j + 1]) * G.to_res;
}

// The cycle's update over its first j vectors: y = H^-1 g (j x j upper triangular),
// dq += P^-1 V y.
void Solver::GmresUpdate(GmresState& G, int j) {
  Workspace& w = *w_;
  const int m = G.m;
  auto& V = *G.V;
  for (int k = j - 1; k >= 0; --k) {
    double acc = G.g[k];
    for (int l = k + 1; l < j; ++l) acc -= G.H[size_t(k) * m + l] * G.y[l];
    const double d = G.H[size_t(k) * m + k];
    G.y[k] = d != 0.0 ? acc / d : 0.0;
  }
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      if (!w.active[i]) continue;
      double a = 0.0;
      for (int k = 0; k < j; ++k) a += G.y[k] * V[k][i];
      w.dq[i] += a * w.inv_diag[i];
    }
  });
}

// Restart from the true residual r = b - A dq; returns its norm.
double Solver::GmresRestart(GmresState& G) {
  Workspace& w = *w_;
  const int m = G.m;
  std::vector<double>& r = w.r;
  Apply(w.dq, r, [&](int64_t i0, int64_t i1, int64_t ch) {
    double s2 = 0.0;
    for (int64_t i = i0; i < i1; ++i) {
      r[i] = w.active[i] ? w.err[i] - r[i] : 0.0;  // err: b (PressureRhs)
      s2 += r[i] * r[i];
    }
    w.partial[size_t(ch) * (m + 2)] = s2;
  });
  return std::sqrt(G.SumSlot(w.partial, 0));
}

}  // namespace ctcr::fluid::detail
