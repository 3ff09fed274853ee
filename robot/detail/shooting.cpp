#include "robot/detail/shooting.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "robot/detail/newton.h"
#include "robot/detail/rod_ode.h"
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
    g.inv_EI_sum = EI_sum > 0.0 ? 1.0 / EI_sum : 0.0;
    g.n_steps = reuse ? steps_from->seg[j].n_steps
                      : std::max(1, static_cast<int>(std::ceil((g.s1 - g.s0) / max_step_m - 1e-9)));
  }
}

namespace {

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
  double x[kUnloadedStateSize] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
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
      Rk4<false>(g, nullptr, h, x);
      if (nodes) nodes->push_back(MakeNode(k + 1 == g.n_steps ? g.s1 : g.s0 + (k + 1) * h, x, j));
    }
    for (int i = 0; i < 3; ++i)
      if (g.ends_here >> i & 1u) out->residual[i] = x[15 + i];
  }
  out->p_tip = Eigen::Vector3d(x[0], x[1], x[2]);
  out->R_tip = InnerTipFrame(x);
}

namespace {

// The unloaded shooting problem for ChordNewton: residual = u_iz at the tube ends.
struct UnloadedProblem {
  const CtcrModel& model;
  const Layout& layout;
  const Joints& q;
  std::vector<Node>* nodes;  // nullable: the accepted solution's nodes
  std::vector<Node> trial_nodes;
  IvpResult accepted, trial, probe;

  Eigen::Vector3d Eval(const Eigen::Vector3d& x, EvalSlot slot) {
    switch (slot) {
      case EvalSlot::kAccepted:
        Integrate(model, layout, q, x, &accepted, nodes);
        return accepted.residual;
      case EvalSlot::kTrial:
        Integrate(model, layout, q, x, &trial, nodes ? &trial_nodes : nullptr);
        return trial.residual;
      case EvalSlot::kProbe:
        break;
    }
    Integrate(model, layout, q, x, &probe, nullptr);
    return probe.residual;
  }
  void AcceptTrial() {
    accepted = trial;
    if (nodes) nodes->swap(trial_nodes);
  }
};

}  // namespace

ShootingResult SolveShooting(const CtcrModel& model, const Layout& layout, const Joints& q,
                             FkState* st, std::vector<Node>* nodes) {
  const FkOptions& opt = model.fk_options();
  UnloadedProblem problem{model, layout, q, nodes, {}, {}, {}, {}};
  const Eigen::Vector3d x0 = st->has_warm_start ? st->uz0_per_m : Eigen::Vector3d::Zero();
  const NewtonOutcome<3> n = ChordNewton<3>(problem, x0, st->dres_duz0, st->has_jacobian,
                                            opt.residual_tol_per_m, opt.max_newton_iterations);
  ShootingResult out;
  out.ivp = problem.accepted;
  out.iterations = n.iterations;
  out.residual = n.residual;
  out.converged = n.residual <= opt.residual_tol_per_m && out.ivp.p_tip.allFinite();
  ++st->solves;
  st->integrations += n.evaluations;
  if (out.converged) {
    st->uz0_per_m = n.x;
    st->has_warm_start = true;
    st->dres_duz0 = n.J;
    st->has_jacobian = n.have_J;
  } else {
    ++st->failures;
    st->has_warm_start = false;
    st->has_jacobian = false;
  }
  return out;
}

}  // namespace ctcr::robot::detail
