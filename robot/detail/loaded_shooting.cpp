#include "robot/detail/loaded_shooting.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "robot/detail/rod_ode.h"

namespace ctcr::robot::detail {

namespace {

// Same merge distance as MakeLayout: shorter pieces would round onto their ends.
constexpr double kMergeM = 1e-10;

Segment Piece(const Segment& g, double s0, double s1, bool keeps_ends, double max_step_m) {
  Segment p = g;
  p.s0 = s0;
  p.s1 = s1;
  if (!keeps_ends) p.ends_here = 0;
  p.n_steps = std::max(1, static_cast<int>(std::ceil((s1 - s0) / max_step_m - 1e-9)));
  return p;
}

}  // namespace

void MakeLoadedLayout(const CtcrModel& model, const Joints& q, const std::vector<double>& points_s,
                      LoadedLayout* out) {
  Layout base;
  MakeLayout(model, q, nullptr, &base);
  const double max_step_m = model.fk_options().max_step_mm * 1e-3;
  const int np = static_cast<int>(points_s.size());
  std::vector<int> order(np);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return points_s[a] < points_s[b]; });

  LoadedLayout& L = *out;
  L.seg.clear();
  L.point_segment.assign(np, -1);
  L.s_tip = base.s_tip;
  L.ends_at_base = base.ends_at_base;
  int k = 0;
  for (int j = 0; j < base.n; ++j) {
    const Segment& g = base.seg[j];
    double start = g.s0;
    for (; k < np && points_s[order[k]] < g.s1 - kMergeM; ++k) {
      const double s = points_s[order[k]];
      if (s - start > kMergeM) {
        L.seg.push_back(Piece(g, start, s, false, max_step_m));
        start = s;
      }
      L.point_segment[order[k]] = static_cast<int>(L.seg.size()) - 1;
    }
    L.seg.push_back(Piece(g, start, g.s1, true, max_step_m));
    for (; k < np && points_s[order[k]] <= g.s1 + kMergeM; ++k)
      L.point_segment[order[k]] = static_cast<int>(L.seg.size()) - 1;
  }
  L.EI_tip = !L.seg.empty() && L.seg.back().inv_EI_sum > 0.0 ? 1.0 / L.seg.back().inv_EI_sum : 1.0;
}

void IntegrateLoaded(const LoadedLayout& layout, const Joints& q, const Vector6d& xu,
                     const std::vector<Eigen::Vector3d>& F_points_B, LoadedIvp* out,
                     std::vector<Node>* nodes, std::vector<LoadedNodeState>* node_states) {
  const int ns = static_cast<int>(layout.seg.size());
  // Internal force on each segment: every point force at or beyond its end.
  std::vector<Eigen::Vector3d> n_seg(ns, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < F_points_B.size(); ++k) n_seg[layout.point_segment[k]] += F_points_B[k];
  for (int j = ns - 2; j >= 0; --j) n_seg[j] += n_seg[j + 1];

  double x[kLoadedStateSize] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  out->residual.setZero();
  for (int i = 0; i < 3; ++i) {
    x[12 + i] = q[i] - q[3 + i] * xu[i];  // straight part behind the plate twists uniformly
    x[15 + i] = xu[i];
    x[18 + i] = xu[3 + i] * layout.EI_tip;
    if (layout.ends_at_base >> i & 1u) out->residual[i] = xu[i];
  }
  auto record = [&](double s, int segment) {
    if (nodes) {
      Node n;
      n.s = s;
      n.p = Eigen::Vector3d(x[0], x[1], x[2]);
      n.R = Eigen::Map<const Eigen::Matrix3d>(x + 3);
      n.segment = segment;
      nodes->push_back(n);
    }
    if (node_states)
      node_states->push_back({Eigen::Vector3d(x[18], x[19], x[20]), Eigen::Vector3d(x[15], x[16], x[17]),
                              Eigen::Vector3d(x[12], x[13], x[14])});
  };
  if (nodes) nodes->clear();
  if (node_states) node_states->clear();
  record(0.0, 0);
  out->p_points.assign(layout.point_segment.size(), Eigen::Vector3d::Zero());
  for (int j = 0; j < ns; ++j) {
    const Segment& g = layout.seg[j];
    const double h = (g.s1 - g.s0) / g.n_steps;
    for (int k = 0; k < g.n_steps; ++k) {
      Rk4<true>(g, n_seg[j].data(), h, x);
      record(k + 1 == g.n_steps ? g.s1 : g.s0 + (k + 1) * h, j);
    }
    for (int i = 0; i < 3; ++i)
      if (g.ends_here >> i & 1u) out->residual[i] = x[15 + i];
    for (std::size_t k = 0; k < out->p_points.size(); ++k)
      if (layout.point_segment[k] == j) out->p_points[k] = Eigen::Vector3d(x[0], x[1], x[2]);
  }
  for (int i = 0; i < 3; ++i) out->residual[3 + i] = x[18 + i] / layout.EI_tip;
  out->p_tip = Eigen::Vector3d(x[0], x[1], x[2]);
  out->R_tip = InnerTipFrame(x);
}

namespace {

// The loaded shooting problem for ChordNewton.
struct LoadedProblem {
  const LoadedLayout& layout;
  const Joints& q;
  const std::vector<Eigen::Vector3d>& F;
  std::vector<Node>* nodes;
  std::vector<Node> trial_nodes;
  LoadedIvp accepted, trial, probe;

  Vector6d Eval(const Vector6d& x, EvalSlot slot) {
    switch (slot) {
      case EvalSlot::kAccepted:
        IntegrateLoaded(layout, q, x, F, &accepted, nodes);
        return accepted.residual;
      case EvalSlot::kTrial:
        IntegrateLoaded(layout, q, x, F, &trial, nodes ? &trial_nodes : nullptr);
        return trial.residual;
      case EvalSlot::kProbe:
        break;
    }
    IntegrateLoaded(layout, q, x, F, &probe, nullptr);
    return probe.residual;
  }
  void AcceptTrial() {
    std::swap(accepted, trial);
    if (nodes) nodes->swap(trial_nodes);
  }
};

}  // namespace

LoadedShooting SolveLoadedShooting(const CtcrModel& model, const LoadedLayout& layout,
                                   const Joints& q, const std::vector<Eigen::Vector3d>& F_points_B,
                                   const Vector6d& x0, const Matrix6d& J0, bool have_J0,
                                   std::vector<Node>* nodes) {
  const FkOptions& opt = model.fk_options();
  LoadedProblem problem{layout, q, F_points_B, nodes, {}, {}, {}, {}};
  LoadedShooting out;
  out.newton = ChordNewton<6>(problem, x0, J0, have_J0, opt.residual_tol_per_m, opt.max_newton_iterations);
  out.ivp = std::move(problem.accepted);
  out.converged = out.newton.residual <= opt.residual_tol_per_m && out.ivp.p_tip.allFinite() &&
                  out.newton.x.allFinite();
  return out;
}

}  // namespace ctcr::robot::detail
