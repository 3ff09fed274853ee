#include "engine/tube_sweep.h"

#include <algorithm>
#include <cmath>

namespace ctcr::engine {

namespace {
// Thinner than any wall or corner the scenes have (the thinnest wall is 3 mm).
constexpr double kSampleM = 0.25e-3;
// 0.25 mm / 2^20: the entry to well under a nanometre.
constexpr int kBisections = 20;
// Central differences of the SDF for the entry's normal, well inside a mesh facet.
constexpr double kGradStepM = 2e-5;
}  // namespace

Eigen::Vector3d PreviousPointP(const TubeContactState& st, double s) {
  const auto& S = st.prev_s_m;
  const auto& P = st.prev_p_P;
  if (s <= S.front()) return P.front();
  if (s >= S.back()) return P.back();
  const std::size_t k = std::upper_bound(S.begin(), S.end(), s) - S.begin();
  const double h = S[k] - S[k - 1], t = (s - S[k - 1]) / h;
  const Eigen::Vector3d& a = P[k - 1];
  const Eigen::Vector3d& b = P[k];
  // Tangents from the neighbours (the sampled backbone's own tangents are
  // not kept): central differences, one-sided at the ends.
  auto tangent = [&](std::size_t i) -> Eigen::Vector3d {
    const std::size_t lo = i == 0 ? 0 : i - 1, hi = std::min(i + 1, S.size() - 1);
    return (P[hi] - P[lo]) / (S[hi] - S[lo]);
  };
  const Eigen::Vector3d ta = tangent(k - 1), tb = tangent(k);
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * a + (t3 - 2 * t2 + t) * h * ta + (-2 * t3 + 3 * t2) * b + (t3 - t2) * h * tb;
}

double TunnellingDepth(const TubeBodyState& body, const Eigen::Isometry3d& X_W_P, const TubeContactState& st,
                       const PhantomCollider& collider) {
  if (!st.has_prev) return 0.0;
  const Eigen::Isometry3d X_P_W = X_W_P.inverse();
  double worst = 0.0;
  for (std::size_t k = 0; k < body.p_W.size(); ++k) {
    const Eigen::Vector3d b = X_P_W * body.p_W[k], a = PreviousPointP(st, body.s_m[k]);
    const double len = (b - a).norm();
    if (len <= kSampleM) continue;
    if (collider.SignedDistanceP(a) < 0.0 || collider.SignedDistanceP(b) < 0.0) continue;
    const int n = static_cast<int>(std::ceil(len / kSampleM));
    for (int j = 1; j < n; ++j) worst = std::max(worst, -collider.SignedDistanceP(a + (b - a) * (double(j) / n)));
  }
  return worst;
}

SweepEntry FirstEntry(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const PhantomCollider& collider,
                      double t_max) {
  SweepEntry e;
  auto touches = [&](double t) { return collider.SignedDistanceP(a + (b - a) * t) < r; };
  if (touches(0.0)) return e;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kSampleM)));
  for (int j = 1; j <= n && double(j - 1) / n < t_max; ++j) {
    if (!touches(double(j) / n)) continue;
    double lo = double(j - 1) / n, hi = double(j) / n;
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      (touches(mid) ? hi : lo) = mid;
    }
    e.found = true;
    e.t = lo;
    e.p_P = a + (b - a) * lo;
    Eigen::Vector3d g;
    for (int d = 0; d < 3; ++d) {
      const Eigen::Vector3d step = kGradStepM * Eigen::Vector3d::Unit(d);
      g[d] = collider.SignedDistanceP(e.p_P + step) - collider.SignedDistanceP(e.p_P - step);
    }
    e.n_P = g.normalized();
    return e;
  }
  return e;
}

std::size_t SegmentOfPoint(const TubeBodyState& body, std::size_t k) {
  return std::min(k == 0 ? 0 : k - 1, body.radius_m.size() - 1);
}

int FirstHit(const TubeBodyState& body, const Eigen::Isometry3d& X_W_P, const TubeContactState& st,
             const PhantomCollider& collider, const std::function<bool(double)>& skip, SweepEntry* hit) {
  int k_hit = -1;
  if (!st.has_prev || body.radius_m.empty()) return k_hit;
  const Eigen::Isometry3d X_P_W = X_W_P.inverse();
  for (std::size_t k = 0; k < body.p_W.size(); ++k) {
    if (skip && skip(body.s_m[k])) continue;
    const SweepEntry e = FirstEntry(PreviousPointP(st, body.s_m[k]), X_P_W * body.p_W[k],
                                    body.radius_m[SegmentOfPoint(body, k)], collider, k_hit < 0 ? 1.0 : hit->t);
    if (e.found && (k_hit < 0 || e.t < hit->t)) *hit = e, k_hit = static_cast<int>(k);
  }
  return k_hit;
}

}  // namespace ctcr::engine
