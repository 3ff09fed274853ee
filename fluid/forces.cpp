// The non-pressure forces of a sub-step, applied between the two pressure solves as one
// explicit velocity update: gravity, viscosity (Morris et al. 1997), surface tension
// (Akinci et al. 2013 cohesion and curvature), the hydrostatic part of the wall pressure
// (Adami et al. 2012), wall friction (the Morris term against the wall's mirrored
// velocity) and wall adhesion. Each force is a small function called per particle from
// the one loop in NonPressure, in the order the velocity sums them, so every result
// stays as it was when they were one loop body.

#include <cmath>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

void Solver::NonPressure(double dt) {
  Workspace& w = *w_;
  const int64_t n = N();
  const double nu = p_.kinematic_viscosity();
  // The model's Akinci coefficients and wall friction rate (0: off).
  const double gamma = m_.cohesion_gamma_, wall_gamma = m_.wall_gamma_, friction = m_.wall_friction_rate_;
  const bool tension = gamma > 0.0;
  if (tension) SurfaceNormals();
  w.ax.resize(n); w.ay.resize(n); w.az.resize(n);
  std::vector<std::vector<Hit>> hits(Chunks());
  For([&](int64_t i0, int64_t i1, int64_t c) {
    ViscositySums(i0, i1);
    // The rest in particle order (the wall reactions' order).
    for (int64_t i = i0; i < i1; ++i) {
      const double v0[3] = {s_.vx[i], s_.vy[i], s_.vz[i]};
      const double ax = w.ax[i], ay = w.ay[i], az = w.az[i];
      double t[3] = {0, 0, 0};  // surface tension force / m_i
      if (tension) SurfaceTension(i, gamma, t);
      const double visc = 10.0 * nu * mass_;
      double v[3] = {v0[0] + dt * (g_.x() + visc * ax + t[0]),
                     v0[1] + dt * (g_.y() + visc * ay + t[1]),
                     v0[2] + dt * (g_.z() + visc * az + t[2])};
      HydrostaticWall(i, dt, v, hits[c]);
      if (friction > 0.0) WallFriction(i, dt, friction, v0, v, hits[c]);
      w.ax[i] = v[0]; w.ay[i] = v[1]; w.az[i] = v[2];
    }
  });
  FlushHits(hits);
  if (wall_gamma > 0.0) Adhesion(dt, wall_gamma);
  s_.vx.swap(w.ax); s_.vy.swap(w.ay); s_.vz.swap(w.az);
}

// Akinci normals n_i = h sum m / rho_j grad W_ij, into w_->nx, ny, nz.
void Solver::SurfaceNormals() {
  Workspace& w = *w_;
  const int64_t n = N();
  const NeighbourSlices& nb = w.nb;
  w.nx.resize(n); w.ny.resize(n); w.nz.resize(n);
  For([&](int64_t i0, int64_t i1, int64_t) {
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      LaneD ax{}, ay{}, az{};
      for (int64_t k = 0; k < nb.width(sl); ++k) {
        const float* __restrict g = nb.grad_row(sl, k);
        const LaneD f = 1.0 / GatherLanes(w.rho.data(), nb.nbr_row(sl, k));
        ax += f * LoadLanes(g); ay += f * LoadLanes(g + kLanes); az += f * LoadLanes(g + 2 * kLanes);
      }
      for (int r = 0; r < rows; ++r) {
        const int64_t i = nb.lanes(sl)[r];
        w.nx[i] = h_ * mass_ * ax[r]; w.ny[i] = h_ * mass_ * ay[r]; w.nz[i] = h_ * mass_ * az[r];
      }
    });
  });
}

// Viscosity (Morris 1997 Laplacian) over the chunk [i0, i1), lane by lane: the sum
// of (v_ij . x_ij) / (rho_j (r^2 + 0.01 h^2)) grad W_ij into w_->ax, ay, az.
void Solver::ViscositySums(int64_t i0, int64_t i1) {
  Workspace& w = *w_;
  const NeighbourSlices& nb = w.nb;
  const double h2 = h_ * h_;
  ForSlices(i0, i1, [&](int64_t sl, int rows) {
    const double* __restrict px = s_.x.data();
    const double* __restrict py = s_.y.data();
    const double* __restrict pz = s_.z.data();
    const double* __restrict pvx = s_.vx.data();
    const double* __restrict pvy = s_.vy.data();
    const double* __restrict pvz = s_.vz.data();
    const double* __restrict rho = w.rho.data();
    const int32_t* lanes = nb.lanes(sl);
    const LaneD xl = GatherLanes(px, lanes), yl = GatherLanes(py, lanes),
                zl = GatherLanes(pz, lanes), vxl = GatherLanes(pvx, lanes),
                vyl = GatherLanes(pvy, lanes), vzl = GatherLanes(pvz, lanes);
    LaneD ax_l{}, ay_l{}, az_l{};
    for (int64_t k = 0; k < nb.width(sl); ++k) {
      const int32_t* __restrict nk = nb.nbr_row(sl, k);
      const float* __restrict g = nb.grad_row(sl, k);
      const LaneD dx = xl - GatherLanes(px, nk), dy = yl - GatherLanes(py, nk),
                  dz = zl - GatherLanes(pz, nk);
      const LaneD r2 = dx * dx + dy * dy + dz * dz;
      const LaneD vdotx = (vxl - GatherLanes(pvx, nk)) * dx + (vyl - GatherLanes(pvy, nk)) * dy +
                          (vzl - GatherLanes(pvz, nk)) * dz;
      const LaneD f = vdotx / (GatherLanes(rho, nk) * (r2 + 0.01 * h2));
      ax_l += f * LoadLanes(g); ay_l += f * LoadLanes(g + kLanes); az_l += f * LoadLanes(g + 2 * kLanes);
    }
    for (int r = 0; r < rows; ++r) {
      const int64_t i = lanes[r];
      w.ax[i] = ax_l[r]; w.ay[i] = ay_l[r]; w.az[i] = az_l[r];
    }
  });
}

// Surface tension on particle i, force per unit mass added to t[3]: Akinci cohesion and
// curvature, symmetrised by 2 rho0 / (rho_i + rho_j).
void Solver::SurfaceTension(int64_t i, double gamma, double* t) const {
  const Workspace& w = *w_;
  const NeighbourSlices& nb = w.nb;
  const double xi = s_.x[i], yi = s_.y[i], zi = s_.z[i];
  double tx = t[0], ty = t[1], tz = t[2];
  for (int64_t k = 0; k < nb.count[i]; ++k) {
    const int32_t j = nb.nbr[nb.slot_of[i] + kLanes * k];
    const double dx = xi - s_.x[j], dy = yi - s_.y[j], dz = zi - s_.z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (!(r2 > 0.0)) continue;
    const double rr = std::sqrt(r2);
    const double kij = 2.0 * rho0_ / (w.rho[i] + w.rho[j]);
    const double coh = mass_ * CohesionKernel(rr, h_) / rr;
    tx -= gamma * kij * (coh * dx + (w.nx[i] - w.nx[j]));
    ty -= gamma * kij * (coh * dy + (w.ny[i] - w.ny[j]));
    tz -= gamma * kij * (coh * dz + (w.nz[i] - w.nz[j]));
  }
  t[0] = tx; t[1] = ty; t[2] = tz;
}

// Hydrostatic part of the wall pressure, -(rho0 / rho_i) B g (FluidModel), on particle
// i's velocity v[3]; the reactions into hits.
void Solver::HydrostaticWall(int64_t i, double dt, double* v, std::vector<Hit>& hits) const {
  const Workspace& w = *w_;
  const Eigen::Vector3d p(s_.x[i], s_.y[i], s_.z[i]);
  for (int k = 0; k < w.n_contacts[i]; ++k) {
    const Contact& ct = w.contacts[i * kMaxContacts + k];
    const double gn = g_.dot(ct.n);
    const Eigen::Vector3d a =
        -(rho0_ / w.rho[i]) * (ct.hydro_t * (g_ - gn * ct.n) + ct.hydro_n * gn * ct.n);
    v[0] += dt * a.x(); v[1] += dt * a.y(); v[2] += dt * a.z();
    hits.push_back({ct.id, -mass_ * dt * a, p});
  }
}

// Wall friction: the Morris term against the wall's mirrored velocity 2 v_b - v_i
// (Adami et al. 2012), times wall_friction; backward Euler per contact, so a thin
// layer's large rate cannot overshoot the wall's velocity. v0: the sub-step's velocity
// before any force; v: the one being updated. The reactions into hits.
void Solver::WallFriction(int64_t i, double dt, double friction, const double* v0, double* v,
                          std::vector<Hit>& hits) const {
  const Workspace& w = *w_;
  const Eigen::Vector3d p(s_.x[i], s_.y[i], s_.z[i]);
  for (int k = 0; k < w.n_contacts[i]; ++k) {
    const Contact& ct = w.contacts[i * kMaxContacts + k];
    const Eigen::Vector3d u = Eigen::Vector3d(v0[0], v0[1], v0[2]) - ct.v_b;
    const double un = u.dot(ct.n);
    const double kt = friction * ct.friction_t * dt, kn = friction * ct.friction_n * dt;
    const Eigen::Vector3d dv = -(kt / (1.0 + kt)) * (u - un * ct.n) - (kn / (1.0 + kn)) * un * ct.n;
    v[0] += dv.x(); v[1] += dv.y(); v[2] += dv.z();
    hits.push_back({ct.id, -mass_ * dv, p});
  }
}

// Adhesion: the wall pulls with the liquid's own cohesion kernel integrated over the
// solid, times FluidParams::adhesion, and takes the reaction. Akinci's adhesion kernel
// (h/2 < r < h) balanced too little of the cohesion a wall particle misses: the Bowl
// read 6% density error and 0.2 m/s currents along its floor; this, 1.5% and 0.033 m/s.
// On the new velocities (in w_->ax, ay, az), serially, in particle order.
void Solver::Adhesion(double dt, double wall_gamma) {
  Workspace& w = *w_;
  const int64_t n = N();
  for (int64_t i = 0; i < n; ++i)
    for (int k = 0; k < w.n_contacts[i]; ++k) {
      const Contact& ct = w.contacts[i * kMaxContacts + k];
      const Eigen::Vector3d a = -wall_gamma * rho0_ * ct.cohesion * ct.n;  // per unit mass
      w.ax[i] += dt * a.x(); w.ay[i] += dt * a.y(); w.az[i] += dt * a.z();
      AddImpulse(ct.id, -mass_ * dt * a, Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]));
    }
}

}  // namespace ctcr::fluid::detail
