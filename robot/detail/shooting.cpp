#include "robot/detail/shooting.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "robot/kinematics.h"

namespace ctcr::robot::detail {

void MakeLayout(const CtcrModel& model, const Joints& q, const Layout* steps_from, Layout* out) {
  double ends[3], cstart[3];
  double s_tip = 0.0;
  for (int i = 0; i < 3; ++i) {
    const TubeSI& t = model.tube(i);
    ends[i] = q[3 + i] + t.length_m;
    cstart[i] = q[3 + i] + t.straight_length_m;
    s_tip = std::max(s_tip, ends[i]);
  }
  // Transition points in (0, s_tip); points closer than kMergeM are one point,
  // so no segment is so short that its midpoint rounds onto an end (which
  // would leave it without tubes). The plate and the tip always survive.
  constexpr double kMergeM = 1e-10;
  std::array<double, 6> inner_pts{};
  int ni = 0;
  for (int i = 0; i < 3; ++i) {
    if (ends[i] > 0.0 && ends[i] < s_tip) inner_pts[ni++] = ends[i];
    if (cstart[i] > 0.0 && cstart[i] < s_tip) inner_pts[ni++] = cstart[i];
  }
  for (int i = 1; i < ni; ++i)  // insertion sort of at most 6 points
    for (int j = i; j > 0 && inner_pts[j] < inner_pts[j - 1]; --j) std::swap(inner_pts[j], inner_pts[j - 1]);
  std::array<double, 8> pts{};
  int np = 0;
  pts[np++] = 0.0;
  for (int i = 0; i < ni; ++i)
    if (inner_pts[i] - pts[np - 1] > kMergeM) pts[np++] = inner_pts[i];
  if (s_tip > kMergeM) {
    if (np > 1 && s_tip - pts[np - 1] <= kMergeM) pts[np - 1] = s_tip;
    else pts[np++] = s_tip;
  }

  Layout& L = *out;
  L.s_tip = s_tip;
  L.n = std::max(0, np - 1);
  L.ends_at_base = 0;
  for (int i = 0; i < 3; ++i)
    if (!(ends[i] > kMergeM)) L.ends_at_base |= 1u << i;
  const double max_step_m = model.fk_options().max_step_mm * 1e-3;
  const bool reuse = steps_from != nullptr && steps_from->n == L.n;
  for (int j = 0; j < L.n; ++j) {
    Segment& g = L.seg[j];
    g = Segment{};
    g.s0 = pts[j];
    g.s1 = pts[j + 1];
    const double mid = 0.5 * (g.s0 + g.s1);
    double EI_sum = 0.0;
    for (int i = 0; i < 3; ++i) {
      if (ends[i] > mid) {
        g.present |= 1u << i;
        EI_sum += model.tube(i).EI_Nm2;
        g.outermost = i;  // tubes are indexed inner to outer
        if (!(ends[i] > g.s1 + kMergeM)) g.ends_here |= 1u << i;
      }
    }
    for (int i = 0; i < 3; ++i) {
      const TubeSI& t = model.tube(i);
      if ((g.present >> i & 1u) && mid > cstart[i] && t.kappa_per_m != 0.0) {
        g.curved |= 1u << i;
        g.a[i] = t.EI_Nm2 * t.kappa_per_m / EI_sum;
        g.b[i] = t.EI_Nm2 * t.kappa_per_m / t.GJ_Nm2;
      }
    }
    g.n_steps = reuse ? steps_from->seg[j].n_steps
                      : std::max(1, static_cast<int>(std::ceil((g.s1 - g.s0) / max_step_m - 1e-9)));
  }
}

namespace {

// State layout: p (0-2), R column-major (3-11), psi (12-14), uz (15-17).
constexpr int kN = 18;

inline void Deriv(const Segment& g, const double* x, double* dx) {
  double c[3] = {0, 0, 0}, s[3] = {0, 0, 0};
  double ux = 0.0, uy = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (g.curved >> i & 1u) {
      c[i] = std::cos(x[12 + i]);
      s[i] = std::sin(x[12 + i]);
      ux -= g.a[i] * s[i];
      uy += g.a[i] * c[i];
    }
  }
  for (int k = 0; k < 3; ++k) {
    dx[k] = x[9 + k];
    dx[3 + k] = -uy * x[9 + k];
    dx[6 + k] = ux * x[9 + k];
    dx[9 + k] = uy * x[3 + k] - ux * x[6 + k];
  }
  for (int i = 0; i < 3; ++i) {
    dx[12 + i] = (g.present >> i & 1u) ? x[15 + i] : 0.0;
    dx[15 + i] = (g.curved >> i & 1u) ? g.b[i] * (c[i] * ux + s[i] * uy) : 0.0;
  }
}

inline void Rk4(const Segment& g, double h, double* x) {
  double k1[kN], k2[kN], k3[kN], k4[kN], t[kN];
  Deriv(g, x, k1);
  for (int i = 0; i < kN; ++i) t[i] = x[i] + 0.5 * h * k1[i];
  Deriv(g, t, k2);
  for (int i = 0; i < kN; ++i) t[i] = x[i] + 0.5 * h * k2[i];
  Deriv(g, t, k3);
  for (int i = 0; i < kN; ++i) t[i] = x[i] + h * k3[i];
  Deriv(g, t, k4);
  const double h6 = h / 6.0;
  for (int i = 0; i < kN; ++i) x[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

Node MakeNode(double s, const double* x, int segment) {
  Node n;
  n.s = s;
  n.p = Eigen::Vector3d(x[0], x[1], x[2]);
  n.R = Eigen::Map<const Eigen::Matrix3d>(x + 3);
  n.segment = segment;
  return n;
}

}  // namespace

void Integrate(const CtcrModel& model, const Layout& layout, const Joints& q,
               const Eigen::Vector3d& uz0, IvpResult* out, std::vector<Node>* nodes) {
  double x[kN] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  out->residual.setZero();
  for (int i = 0; i < 3; ++i) {
    x[12 + i] = q[i] - q[3 + i] * uz0[i];  // straight part behind the plate twists uniformly
    x[15 + i] = uz0[i];
    if (layout.ends_at_base >> i & 1u) out->residual[i] = uz0[i];
  }
  if (nodes) {
    nodes->clear();
    nodes->push_back(MakeNode(0.0, x, 0));
  }
  for (int j = 0; j < layout.n; ++j) {
    const Segment& g = layout.seg[j];
    const double h = (g.s1 - g.s0) / g.n_steps;
    for (int k = 0; k < g.n_steps; ++k) {
      Rk4(g, h, x);
      if (nodes) nodes->push_back(MakeNode(k + 1 == g.n_steps ? g.s1 : g.s0 + (k + 1) * h, x, j));
    }
    for (int i = 0; i < 3; ++i)
      if (g.ends_here >> i & 1u) out->residual[i] = x[15 + i];
  }
  out->p_tip = Eigen::Vector3d(x[0], x[1], x[2]);
  const Eigen::Map<const Eigen::Matrix3d> R(x + 3);
  const double c = std::cos(x[12]), s = std::sin(x[12]);
  out->R_tip.col(0) = c * R.col(0) + s * R.col(1);
  out->R_tip.col(1) = -s * R.col(0) + c * R.col(1);
  out->R_tip.col(2) = R.col(2);
  // RK4 leaves ~1e-7 of non-orthonormality after a 25 mm step; its variation
  // with q would leak into finite-difference angular velocities.
  out->R_tip = Eigen::Quaterniond(out->R_tip).normalized().toRotationMatrix();
}

ShootingResult SolveShooting(const CtcrModel& model, const Layout& layout, const Joints& q,
                             FkState* st, std::vector<Node>* nodes) {
  const FkOptions& opt = model.fk_options();
  ShootingResult out;
  Eigen::Vector3d x = st->has_warm_start ? st->uz0_per_m : Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = st->dres_duz0;
  bool have_J = st->has_jacobian;
  bool fresh_J = false;
  long n_int = 0;

  std::vector<Node> trial;
  std::vector<Node>* trial_nodes = nodes ? &trial : nullptr;
  IvpResult r;
  Integrate(model, layout, q, x, &r, nodes);
  ++n_int;
  double rn = r.residual.cwiseAbs().maxCoeff();
  int it = 0;
  while (!(rn <= opt.residual_tol_per_m) && it < opt.max_newton_iterations) {
    if (!have_J) {
      // Forward differences of the residual in each base torsion.
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
        Eigen::Vector3d xk = x;
        xk[k] += h;
        IvpResult rk;
        Integrate(model, layout, q, xk, &rk, nullptr);
        ++n_int;
        J.col(k) = (rk.residual - r.residual) / h;
      }
      have_J = fresh_J = true;
    }
    ++it;
    const Eigen::Vector3d dx = -J.partialPivLu().solve(r.residual);
    bool accepted = false;
    double lambda = 1.0;
    IvpResult rt;
    double rn_t = rn;
    for (int ls = 0; ls < 8 && dx.allFinite(); ++ls, lambda *= 0.5) {
      Integrate(model, layout, q, x + lambda * dx, &rt, trial_nodes);
      ++n_int;
      rn_t = rt.residual.cwiseAbs().maxCoeff();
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
    if (nodes) nodes->swap(trial);
  }
  out.ivp = r;
  out.iterations = it;
  out.residual = rn;
  out.converged = rn <= opt.residual_tol_per_m && r.p_tip.allFinite();
  ++st->solves;
  st->integrations += n_int;
  if (out.converged) {
    st->uz0_per_m = x;
    st->has_warm_start = true;
    st->dres_duz0 = J;
    st->has_jacobian = have_J;
  } else {
    ++st->failures;
    st->has_warm_start = false;
    st->has_jacobian = false;
  }
  return out;
}

}  // namespace ctcr::robot::detail
