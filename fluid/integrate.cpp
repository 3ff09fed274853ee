// Integration: symplectic Euler (the velocity is the sub-step's new one), then the
// wall clearance: a particle that ends closer than wall_clearance_factor spacings to a
// body or capsule is pushed out along the wall's normal (two passes settle corners) and
// its velocity into the wall removed, the impulse going to the wall. A body query is
// skipped where a Lipschitz bound on the baked distance rules a projection out; the
// bound carries to the next sub-step's contacts (Workspace::body_lb).

#include <algorithm>
#include <limits>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

int64_t Solver::Integrate(double dt, const Poses& end) {
  const int nb = m_.body_count();
  const double clear = p_.wall_clearance_factor * p_.particle_spacing_m;
  const int64_t chunks = Chunks();
  // Per-chunk projection impulses, summed in chunk order (determinism).
  std::vector<std::vector<Hit>> J(chunks);
  std::vector<int64_t> projected(chunks, 0);
  Workspace& w = *w_;
  w.body_lb.resize(N());
  const CapsuleCull cull(end.capsules, clear);  // a capsule projects only for d < clear
  For([&](int64_t i0, int64_t i1, int64_t c) {
    for (int64_t i = i0; i < i1; ++i) {
      const Eigen::Vector3d p0(s_.x[i], s_.y[i], s_.z[i]);
      Eigen::Vector3d p(s_.x[i] + dt * s_.vx[i], s_.y[i] + dt * s_.vy[i], s_.z[i] + dt * s_.vz[i]);
      Eigen::Vector3d v(s_.vx[i], s_.vy[i], s_.vz[i]);
      // A non-finite prediction (a NaN in the solve) queries nothing: BakedSdf::Cell
      // would cast NaN to int. It moves on as it is, and the sub-step's end reports it.
      const bool finite = p.allFinite();
      // Skip the body queries where the distance at the sub-step start, less the
      // body-frame motion times the baked distance's Lipschitz bound, clears the wall:
      // such a query could not project (results identical, a third of the queries).
      bool near_body = nb > 0 && finite;
      double move_i = 0.0;
      if (near_body) {
        for (int b = 0; b < nb; ++b)
          move_i = std::max(move_i, (end.X_body_W[b] * p - start_.X_body_W[b] * p0).norm());
        near_body = w.body_dist[i] - kBakedLipschitz * move_i < clear + kClearSlackM;
      }
      bool moved = false;
      // Two passes settle corners; after a first pass that moved nothing, a second
      // would query the same point and move nothing either.
      for (int pass = 0; finite && pass < 2 && (pass == 0 || moved); ++pass) {
        auto fix = [&](double d, const Eigen::Vector3d& n, const Eigen::Vector3d& vb, int id) {
          if (d >= clear) return;
          moved = true;
          p += (clear - d) * n;
          const double vn = (v - vb).dot(n);
          if (vn < 0.0) {
            v -= vn * n;
            J[c].push_back({id, mass_ * vn * n, p});  // impulse on the wall
          }
        };
        for (int b = 0; b < nb && (near_body || moved); ++b) {
          Eigen::Vector3d n_B;
          const double d = m_.BodyDistance(b, end.X_body_W[b] * p, &n_B);
          if (d >= clear) continue;
          const Eigen::Vector3d r = p - end.X_W_body[b].translation();
          fix(d, end.X_W_body[b].linear() * n_B, end.v_W[b] + end.w_W[b].cross(r), b);
        }
        for (size_t k = 0; k < end.capsules.size() && cull.AnyNear(p); ++k) {
          if (!cull.Near(k, p)) continue;
          Eigen::Vector3d n_W;
          const double d = CapsuleDistance(end.capsules[k], p, &n_W);
          fix(d, n_W, end.capsules[k].v_W, nb + static_cast<int>(k));
        }
      }
      projected[c] += moved;
      s_.x[i] = p.x(); s_.y[i] = p.y(); s_.z[i] = p.z();
      s_.vx[i] = v.x(); s_.vy[i] = v.y(); s_.vz[i] = v.z();
      if (nb > 0)
        w.body_lb[i] = (near_body || moved || !finite) ? -std::numeric_limits<double>::infinity()
                                                       : w.body_dist[i] - kBakedLipschitz * move_i;
    }
  });
  FlushHits(J);
  int64_t total = 0;
  for (const int64_t k : projected) total += k;
  return total;
}

}  // namespace ctcr::fluid::detail
