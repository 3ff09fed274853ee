// Wall contacts: for each particle, the bodies and capsules within the support of it
// (at most kMaxContacts), each with its wall volume fraction psi and gradient, the
// wall's velocity and normal, and the hydrostatic, cohesion and friction table values
// there; then the same contacts as wall terms, slice by slice, for the solver's sweeps.

#include <algorithm>
#include <limits>

#include "fluid/detail/baked_sdf.h"
#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

void Solver::Contacts(const Poses& poses) {
  Workspace& w = *w_;
  const int64_t n = N();
  w.n_contacts.assign(n, 0);
  w.contacts.resize(n * kMaxContacts);
  w.body_dist.resize(n);
  const int nb = m_.body_count();
  const bool have_lb = int64_t(w.body_lb.size()) == n;
  // A capsule adds a contact only for d + wall_shift < h.
  const CapsuleCull cull(poses.capsules, h_ - m_.wall_shift_);
  // Out of every body's reach by its carried bound: no body query.
  auto far = [&](int64_t i) { return have_lb && w.body_lb[i] + m_.wall_shift_ >= h_; };
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      // The grid nodes of a particle kPrefetchAhead on, loading while this one runs.
      const int64_t ia = i + kPrefetchAhead;
      if (ia < i1 && !far(ia))
        for (int b = 0; b < nb; ++b)
          m_.bodies_[b]->Prefetch(poses.X_body_W[b] * Eigen::Vector3d(s_.x[ia], s_.y[ia], s_.z[ia]));
      ParticleContacts(poses, cull, i, far(i));
    }
  });
  WallTerms();
}

// Particle i's contacts, and its least body distance (or, far from every body, its
// carried bound).
void Solver::ParticleContacts(const Poses& poses, const CapsuleCull& cull, int64_t i, bool far_i) {
  Workspace& w = *w_;
  const int nb = m_.body_count();
  const bool cohesion = m_.wall_gamma_ > 0.0, friction = m_.wall_friction_rate_ > 0.0;
  const Eigen::Vector3d p(s_.x[i], s_.y[i], s_.z[i]);
  int nc = 0;
  double dmin = std::numeric_limits<double>::infinity();
  if (far_i) dmin = w.body_lb[i];  // keep the bound
  // d: distance (wall cohesion, normal); dv, gv_W: volume distance and its gradient.
  auto add = [&](double d, const Eigen::Vector3d& n_W, const Eigen::Vector3d& v_b, int id,
                 double dv, const Eigen::Vector3d& gv_W) {
    if (std::min(d, dv) + m_.wall_shift_ >= h_ || nc >= kMaxContacts) return;
    Contact& c = w.contacts[i * kMaxContacts + nc++];
    const double ds = dv + m_.wall_shift_;
    c.psi = m_.WallVolumeAt(ds, gv_W, &c.grad_psi);
    c.v_b = v_b;
    c.n = n_W;
    if (cohesion) c.cohesion = m_.WallTable(m_.wall_cohesion_table_, d);
    m_.AddWallBarrier(d, n_W, &c.psi, &c.grad_psi);
    // No nearer than the first lattice layer: a particle the clearance holds closer
    // still misses only that layer's share of its neighbourhood. With the raw
    // distance the wall ring was over-supported (hydrostatic slope 0.95 rho g and a
    // wall-driven circulation with 100x the settled kinetic energy).
    // At the shift-only fit's distance: B is the geometric half-space integral.
    const double dh = dv + m_.hydro_shift_;
    const double dl = std::max(dh, 0.5 * p_.particle_spacing_m + m_.hydro_shift_);
    c.hydro_t = m_.HydroTable(m_.wall_hydro_t_, dl);
    c.hydro_n = m_.HydroTable(m_.wall_hydro_n_, dl);
    if (friction) {  // the default slips: no lookups in this hot loop
      c.friction_t = m_.HydroTable(m_.wall_friction_t_, dl);
      c.friction_n = m_.HydroTable(m_.wall_friction_n_, dl);
    }
    c.id = id;
  };
  for (int b = 0; b < nb && !far_i; ++b) {
    Eigen::Vector3d n_B;
    const Eigen::Vector3d p_B = poses.X_body_W[b] * p;
    const double d = m_.BodyDistance(b, p_B, &n_B);
    dmin = std::min(dmin, d);
    if (d + m_.wall_shift_ >= h_) continue;
    Eigen::Vector3d gv_B;
    const double dv = m_.bodies_[b]->VolumeDistance(p_B, &gv_B);
    const Eigen::Vector3d r = p - poses.X_W_body[b].translation();
    const Eigen::Matrix3d& R = poses.X_W_body[b].linear();
    add(d, R * n_B, poses.v_W[b] + poses.w_W[b].cross(r), b, dv, R * gv_B);
  }
  if (cull.AnyNear(p))  // p stays put here: one test for the whole tube
    for (size_t k = 0; k < poses.capsules.size(); ++k) {
      if (!cull.Near(k, p)) continue;
      Eigen::Vector3d n_W;
      const double d = CapsuleDistance(poses.capsules[k], p, &n_W);
      add(d, n_W, poses.capsules[k].v_W, nb + static_cast<int>(k), d, n_W);
    }
  w.n_contacts[i] = nc;
  w.body_dist[i] = dmin;
}

// The wall terms, slice by slice, lane by lane (Workspace::wall), and each chunk's in
// particle order (Workspace::wall_by_particle).
void Solver::WallTerms() {
  Workspace& w = *w_;
  const int64_t n = N();
  const int64_t slices = (n + kLanes - 1) / kLanes;
  w.wall_first.resize(slices + 1);
  int64_t total = 0;
  for (int64_t sl = 0; sl < slices; ++sl) {
    w.wall_first[sl] = total;
    const int rows = static_cast<int>(std::min<int64_t>(kLanes, n - sl * kLanes));
    for (int r = 0; r < rows; ++r) total += w.n_contacts[w.nb.lanes(sl)[r]];
  }
  w.wall_first[slices] = total;
  w.wall.resize(total);
  w.wall_by_particle.resize(total);
  For([&](int64_t i0, int64_t i1, int64_t) {
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      int64_t t = w.wall_first[sl];
      for (int r = 0; r < rows; ++r) {
        const int64_t i = w.nb.lanes(sl)[r];
        for (int k = 0; k < w.n_contacts[i]; ++k) {
          const Contact& ct = w.contacts[i * kMaxContacts + k];
          w.wall[t++] = {ct.grad_psi, ct.v_b, i, r, ct.id};
        }
      }
    });
    int64_t t = w.wall_first[i0 / kLanes];  // the chunk's slices hold its particles
    for (int64_t i = i0; i < i1; ++i)
      for (int k = 0; k < w.n_contacts[i]; ++k) {
        const Contact& ct = w.contacts[i * kMaxContacts + k];
        w.wall_by_particle[t++] = {ct.grad_psi, ct.v_b, i, -1, ct.id};
      }
  });
}

}  // namespace ctcr::fluid::detail
