// The pressure operator of both solves, matrix-free on the neighbour slices:
// M = J J_c^T, with J the SPH velocity divergence (fluid and walls) and J_c^T the
// pressure acceleration, whose wall part is wall_c_ times the wall volume gradient
// (FluidParams::wall_pressure_factor; with 1, M is symmetric). Solver::Apply (in
// detail/solver.h) is M x on the active set; the solvers (pressure_cg.cpp,
// pressure_gmres.cpp) and the right-hand side (pressure_solve.cpp) use these pieces.

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

// a = J^T x (acceleration per unit pressure pattern x) into w_->ax, ay, az, gather.
void Solver::ApplyJt(const std::vector<double>& xv) {
  Workspace& w = *w_;
  const NeighbourSlices& nb = w.nb;
  For([&](int64_t i0, int64_t i1, int64_t) {
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      const double* __restrict xp = xv.data();
      const int32_t* lanes = nb.lanes(sl);
      const LaneD xl = GatherLanes(xp, lanes);
      LaneD ax_l{}, ay_l{}, az_l{};
      for (int64_t k = 0; k < nb.width(sl); ++k) {
        const float* __restrict g = nb.grad_row(sl, k);
        const LaneD f = xl + GatherLanes(xp, nb.nbr_row(sl, k));
        ax_l += f * LoadLanes(g);
        ay_l += f * LoadLanes(g + kLanes);
        az_l += f * LoadLanes(g + 2 * kLanes);
      }
      for (int r = 0; r < rows; ++r) {
        const int64_t i = lanes[r];
        w.ax[i] = mass_ * ax_l[r]; w.ay[i] = mass_ * ay_l[r]; w.az[i] = mass_ * az_l[r];
      }
      for (int64_t t = w.wall_first[sl]; t < w.wall_first[sl + 1]; ++t) {
        const WallTerm& wt = w.wall[t];
        const double xi = xl[wt.lane];
        if (xi == 0.0) continue;
        const double f = wall_c_ * rho0_ * xi;
        w.ax[wt.i] += f * wt.grad_psi.x(); w.ay[wt.i] += f * wt.grad_psi.y();
        w.az[wt.i] += f * wt.grad_psi.z();
      }
    });
  });
}

// Divergence of a per-particle vector field (fluid part, plus walls with velocity)
// at the particles of slice sl, into out (per particle). Callers sum over it in
// particle order afterwards: the lanes are in another order.
void Solver::Divergence(const std::vector<double>& vx, const std::vector<double>& vy,
                        const std::vector<double>& vz, bool with_wall_velocity, int64_t sl,
                        int rows, std::vector<double>& out) const {
  const Workspace& w = *w_;
  const NeighbourSlices& nb = w.nb;
  double div[kLanes];
  const double* __restrict px = vx.data();
  const double* __restrict py = vy.data();
  const double* __restrict pz = vz.data();
  const int32_t* lanes = nb.lanes(sl);
  const LaneD xl = GatherLanes(px, lanes), yl = GatherLanes(py, lanes), zl = GatherLanes(pz, lanes);
  LaneD div_l{};
  for (int64_t k = 0; k < nb.width(sl); ++k) {
    const int32_t* __restrict nk = nb.nbr_row(sl, k);
    const float* __restrict g = nb.grad_row(sl, k);
    div_l += (xl - GatherLanes(px, nk)) * LoadLanes(g) +
             (yl - GatherLanes(py, nk)) * LoadLanes(g + kLanes) +
             (zl - GatherLanes(pz, nk)) * LoadLanes(g + 2 * kLanes);
  }
  for (int r = 0; r < rows; ++r) div[r] = mass_ * div_l[r];
  for (int64_t t = w.wall_first[sl]; t < w.wall_first[sl + 1]; ++t) {
    const WallTerm& wt = w.wall[t];
    const int r = wt.lane;
    Eigen::Vector3d v(xl[r], yl[r], zl[r]);
    if (with_wall_velocity) v -= wt.v_b;
    div[r] += rho0_ * v.dot(wt.grad_psi);
  }
  for (int r = 0; r < rows; ++r) out[lanes[r]] = div[r];
}

void Solver::ApplyVelocity(const std::vector<double>& xv, double dt) {  // v -= dt J^T x
  Workspace& w = *w_;
  ApplyJt(xv);
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      s_.vx[i] -= dt * w.ax[i]; s_.vy[i] -= dt * w.ay[i]; s_.vz[i] -= dt * w.az[i];
    }
  });
}

}  // namespace ctcr::fluid::detail
