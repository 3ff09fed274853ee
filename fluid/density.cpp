// Density (fluid and walls) at the sub-step start and the DFSPH factor: the diagonal
// of the pressure operator M = J J_c^T (pressure_operator.cpp), its Jacobi
// preconditioner; and the density errors the step reports.

#include <algorithm>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

void Solver::DensityAndFactor() {
  Workspace& w = *w_;
  const int64_t n = N();
  w.rho.resize(n);
  w.inv_diag.resize(n);
  const int64_t chunks = Chunks();
  w.partial.assign(2 * chunks, 0.0);
  const double w0 = k_.W(0.0);
  const NeighbourSlices& nb = w.nb;
  For([&](int64_t i0, int64_t i1, int64_t c) {
    double sum_err = 0.0, max_err = 0.0;
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
    LaneD ws_l = LaneD{} + w0, sx_l{}, sy_l{}, sz_l{}, s2_l{};
    for (int64_t k = 0; k < nb.width(sl); ++k) {
      const float* __restrict g = nb.grad_row(sl, k);
      const LaneD gx = LoadLanes(g), gy = LoadLanes(g + kLanes), gz = LoadLanes(g + 2 * kLanes);
      ws_l += LoadLanes(nb.w_row(sl, k));
      sx_l += gx; sy_l += gy; sz_l += gz;
      s2_l += gx * gx + gy * gy + gz * gz;
    }
    for (int r = 0; r < rows; ++r) {
      const int64_t i = nb.lanes(sl)[r];
      double sx = sx_l[r], sy = sy_l[r], sz = sz_l[r], s2 = s2_l[r];
      double rho = mass_ * ws_l[r];
      if (!s_.mass_fraction.empty()) rho -= mass_ * (1.0 - s_.mass_fraction[i]) * w0;  // itself
      sx *= mass_; sy *= mass_; sz *= mass_;
      s2 *= mass_ * mass_;
      // Row i of J (density rate) has the wall once, row i of J_c (pressure
      // acceleration) wall_c_ times: the diagonal of J J_c^T is a . b + s2.
      double bx = sx, by = sy, bz = sz;
      for (int k = 0; k < w.n_contacts[i]; ++k) {
        const Contact& ct = w.contacts[i * kMaxContacts + k];
        const Eigen::Vector3d gp = rho0_ * ct.grad_psi;
        sx += gp.x(); sy += gp.y(); sz += gp.z();
        bx += wall_c_ * gp.x(); by += wall_c_ * gp.y(); bz += wall_c_ * gp.z();
        rho += rho0_ * ct.psi;
      }
      w.rho[i] = rho;
      const double den_sym = sx * sx + sy * sy + sz * sz + s2;
      double den = wall_c_ == 1.0 ? den_sym : sx * bx + sy * by + sz * bz + s2;
      // The unsymmetric diagonal can nearly cancel at a wall: the preconditioner
      // only has to be close, so fall back to the symmetric one there.
      if (den < 0.25 * den_sym) den = den_sym;
      w.inv_diag[i] = den > 1e-30 ? 1.0 / den : 0.0;
    }
    });
    for (int64_t i = i0; i < i1; ++i) {  // in particle order: the sum's order
      // A leaving particle is inside the sink, held by no constraint (PressureSolve).
      const double e = Leaving(i) ? 0.0 : std::max(w.rho[i] - rho0_, 0.0) / rho0_;
      sum_err += e;
      max_err = std::max(max_err, e);
    }
    w.partial[c] = sum_err;
    w.partial[chunks + c] = max_err;
  });
  s_.density_kg_per_m3 = w.rho;
  mean_err_ = n > 0 ? SumPartials(chunks) / n : 0.0;
  max_err_ = 0.0;
  for (int64_t c = 0; c < chunks; ++c) max_err_ = std::max(max_err_, w.partial[chunks + c]);
}

}  // namespace ctcr::fluid::detail
