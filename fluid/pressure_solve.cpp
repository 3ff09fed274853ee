// The pressure solves of a sub-step, for q = p / rho^2: the divergence solve (drive
// d(rho)/dt to zero) and the density solve (drive the predicted density to rho0,
// warm-started from the last sub-step's pressure). Each builds its right-hand side
// on an active set, solves M dq = b with CG (pressure_cg.cpp) or, where M is
// unsymmetric, GMRES (pressure_gmres.cpp), keeps the pressure non-negative, applies
// it to the velocities and hands its wall reaction to the bodies (AddLoads).

#include <algorithm>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

// Pressure solve as a preconditioned Krylov method on M q = b, M = J J_c^T with J the
// SPH velocity divergence (fluid and walls) (pressure_operator.cpp); with wall_c_ = 1
// M is symmetric positive semi-definite and its diagonal is the DFSPH factor.
// Free-surface particles (no compression, no pressure) are held at q = 0 for the
// solve (active set fixed at its start); q >= 0 is enforced after it. CG removes
// long-wavelength errors (a tall column) that Jacobi leaves for hundreds of
// iterations; measured: see fluid/README.md.
// divergence: drive d(rho)/dt to zero; else drive predicted density to rho0.
// Converged: the residual it stopped at is within the tolerance (on whichever iteration).
Solver::SolveResult Solver::PressureSolve(bool divergence, double dt) {
  Workspace& w = *w_;
  const int64_t n = N();
  if (n == 0) return {};
  auto& q = divergence ? w.qdiv : w.q;
  const double tol = divergence ? p_.divergence_tolerance : p_.density_tolerance;
  w.ax.resize(n); w.ay.resize(n); w.az.resize(n);
  if (!divergence) {
    // Warm start from the last sub-step's pressure (physical, so no dt rescale).
    q.resize(n);
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) q[i] = s_.pressure_pa[i] / (w.rho[i] * w.rho[i]);
    });
    ApplyVelocity(q, dt);
  } else {
    q.assign(n, 0.0);
  }
  PressureRhs(divergence, dt, q);
  double res = 0.0;
  const int it = wall_c_ != 1.0 ? SolveGmres(dt, tol, &res) : SolveCg(dt, tol, &res);
  // Pressure stays non-negative (no tension): apply only the admissible increment.
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      const double qn = std::max(q[i] + w.dq[i], 0.0);
      w.dq[i] = qn - q[i];
      q[i] = qn;
    }
  });
  ApplyVelocity(w.dq, dt);
  if (!divergence)
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) s_.pressure_pa[i] = q[i] * w.rho[i] * w.rho[i];
    });
  AddLoads(q, dt);
  return {it, res <= tol};
}

// Right-hand side b = (relative compression) / dt^2 on the active set; the same
// pass starts the PCG (r = b, z = M^-1 r, p = z, dq = 0) and its first reductions
// (partial [0, chunks): r.z; [chunks, 2 chunks): sum max(r, 0)). Each reduction is
// summed per chunk in index order, then over chunks in order.
void Solver::PressureRhs(bool divergence, double dt, const std::vector<double>& q) {
  Workspace& w = *w_;
  const int64_t n = N();
  const int64_t chunks = Chunks();
  const NeighbourSlices& nb = w.nb;
  std::vector<double>& b = w.err;
  std::vector<double>& r = w.r;
  std::vector<double>& z = w.z;
  std::vector<double>& pv = w.pv;
  std::vector<double>& Ap = w.Ap;
  std::vector<char>& active = w.active;
  b.resize(n); r.resize(n); z.resize(n); pv.resize(n); Ap.resize(n); active.resize(n);
  w.dq.resize(n);  // the increment being solved for
  w.partial.assign(2 * chunks, 0.0);
  For([&](int64_t i0, int64_t i1, int64_t ch) {
    double rz = 0.0, rpos = 0.0;
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      Divergence(s_.vx, s_.vy, s_.vz, true, sl, rows, Ap);  // Ap: scratch until the iterations
    });
    for (int64_t i = i0; i < i1; ++i) {
      const double div = Ap[i];
      double e;
      char act;
      if (divergence) {
        const int64_t nn = nb.count[i];
        e = (nn < kMinNeighboursDivergence && w.n_contacts[i] == 0) ? 0.0 : dt * div;
        act = e > 0.0;
      } else {
        e = w.rho[i] + dt * div - rho0_;
        act = e > 0.0 || q[i] > 0.0;
      }
      // A leaving particle holds no pressure (zeroed at capture, SinkRemove): it still
      // feels its neighbours' and adds its fading mass to their density, but as an
      // unknown its column is scaled by its mass fraction while its row is not, and the
      // solve gave it pressures 100x the bulk's, blowing up a coarse trial (README).
      if (w.inv_diag[i] == 0.0 || Leaving(i)) act = 0;
      active[i] = act;
      b[i] = act ? e / (dt * dt) : 0.0;
      r[i] = b[i];
      z[i] = r[i] * w.inv_diag[i];
      pv[i] = z[i];
      w.dq[i] = 0.0;
      rz += r[i] * z[i];
      rpos += std::max(r[i], 0.0);
    }
    w.partial[ch] = rz;
    w.partial[chunks + ch] = rpos;
  });
}

// Reaction of the wall pressure on the bodies: the liquid got -dt q rho0 grad_psi per unit mass.
void Solver::AddLoads(const std::vector<double>& qv, double dt) {
  Workspace& w = *w_;
  // Per chunk and body: impulse and its moment about the body origin (start pose),
  // summed over chunks in order (loads are bit-identical for any thread count).
  const int ids = m_.body_count() + 1;
  const int64_t chunks = Chunks();
  w.load_partial.assign(size_t(chunks) * ids, BodyLoad{});
  For([&](int64_t i0, int64_t i1, int64_t c) {
    BodyLoad* acc = &w.load_partial[size_t(c) * ids];
    const int64_t t1 = w.wall_first[(i1 + kLanes - 1) / kLanes];
    for (int64_t t = w.wall_first[i0 / kLanes]; t < t1; ++t) {  // particle order: the sums'
      const WallTerm& wt = w.wall_by_particle[t];
      const int64_t i = wt.i;
      if (qv[i] == 0.0) continue;
      const Eigen::Vector3d J = wall_c_ * mass_ * dt * qv[i] * rho0_ * wt.grad_psi;
      const int id = std::min(wt.id, ids - 1);
      acc[id].force_W += J;
      if (id < ids - 1)
        acc[id].torque_W += (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) -
                             start_.X_W_body[id].translation()).cross(J);
    }
  });
  for (int64_t c = 0; c < chunks; ++c)
    for (int id = 0; id < ids; ++id) {
      impulses_[id].force_W += w.load_partial[size_t(c) * ids + id].force_W;
      impulses_[id].torque_W += w.load_partial[size_t(c) * ids + id].torque_W;
    }
}

void Solver::AddImpulse(int id, const Eigen::Vector3d& J, const Eigen::Vector3d& p_W) {
  const int nb = m_.body_count();
  if (id < nb) {
    impulses_[id].force_W += J;
    impulses_[id].torque_W += (p_W - start_.X_W_body[id].translation()).cross(J);
  } else {
    impulses_[nb].force_W += J;
  }
}

void Solver::FlushHits(const std::vector<std::vector<Hit>>& hits) {
  for (const auto& list : hits)
    for (const Hit& hit : list) AddImpulse(hit.id, hit.J, hit.p);
}

}  // namespace ctcr::fluid::detail
