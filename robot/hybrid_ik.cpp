#include "robot/hybrid_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>
#include <stdexcept>

#include "robot/jacobian.h"
#include "robot/joint_limits.h"

namespace ctcr::robot {

HybridIk::HybridIk(const CtcrModel& model, IkConfig config, std::shared_ptr<const LookupTable> table)
    : model_(model), config_(config), table_(std::move(table)) {
  if (config_.max_iterations < 1) throw std::invalid_argument("ik.max_iterations must be >= 1");
  if (!(config_.tolerance_mm > 0.0)) throw std::invalid_argument("ik.tolerance_mm must be > 0");
  if (!(config_.max_step_mm > 0.0)) throw std::invalid_argument("ik.max_step_mm must be > 0");
  if (!(config_.penalty_fade_mm > 0.0)) throw std::invalid_argument("ik.penalty_fade_mm must be > 0");
  for (double w : config_.wdls.joint_weights)
    if (w < 0.0) throw std::invalid_argument("ik.wdls.joint_weights must be >= 0");
  for (double w : config_.wdls.task_weights)
    if (w < 0.0) throw std::invalid_argument("ik.wdls.task_weights must be >= 0");
}

IkResult HybridIk::Solve(const IkRequest& req, FkState* state) const {
  FkState local;
  FkState* st = state ? state : &local;
  const int max_it = req.max_iterations > 0 ? req.max_iterations : config_.max_iterations;
  const double tol_m = config_.tolerance_mm * 1e-3;
  const double max_step_m = config_.max_step_mm * 1e-3;
  const bool table_ok = req.allow_table && table_ && table_->size() > 0;

  IkResult out;
  Joints q = ProjectToLimits(model_, req.q_current);
  const Joints q_start = q;  // the robot's current joints: the table's joint-distance reference
  double best_r = std::numeric_limits<double>::infinity();
  double ref_r = best_r;  // residual at the last progress (see "Progress" below)
  int since_progress = 0;
  int table_jumps = 0;
  std::vector<int> used_samples;  // sorted
  // The best untried sample depends only on used_samples (target and q_start
  // are fixed), so a lookup that did not jump is kept for the next try.
  std::optional<TableHit> untried;
  out.q = q;

  // Replaces q by the table's best sample not tried before when that is
  // closer than the current tip; at most max_table_jumps jumps per solve
  // (lookups that find nothing closer do not count).
  auto try_table = [&](double r_now) {
    if (!table_ok || table_jumps >= config_.max_table_jumps) return false;
    if (!untried) {
      // Joint distance to where the robot is, not to where the iteration got
      // stuck: a sample near a stuck iterate tends to get stuck the same way.
      untried = table_->Query(req.p_B_target, q_start, config_.table_window_cells, used_samples);
      if (!untried->found && used_samples.empty()) untried = table_->QueryWidening(req.p_B_target, q_start);
    }
    if (!untried->found || !(untried->task_distance_m < r_now)) return false;
    ++table_jumps;
    const int index = untried->index;
    used_samples.insert(std::lower_bound(used_samples.begin(), used_samples.end(), index), index);
    q = untried->q;
    untried.reset();
    out.used_table = true;
    st->has_warm_start = false;  // the sample is unrelated to the last solve
    since_progress = 0;
    ref_r = std::numeric_limits<double>::infinity();
    return true;
  };

  int it = 0;
  for (; it < max_it; ++it) {
    const JacobianResult jr = ComputeTipJacobian(model_, q, st);
    if (!jr.converged) {
      // FK failed here: go back to the best q so far, or stop.
      if (try_table(std::numeric_limits<double>::infinity())) continue;
      break;
    }
    const Eigen::Vector3d p_tip = jr.X_B_tip.translation();
    const Eigen::Vector3d e = req.p_B_target - p_tip;
    const double r = e.norm();
    if (r < best_r) {
      best_r = r;
      out.q = q;
      out.p_B_tip = p_tip;
    }
    if (r <= tol_m) {
      out.converged = true;
      break;
    }
    // Progress: 0.1% of the residual (or a tenth of the tolerance), so unreachable
    // targets still creep to their local optimum before the solve gives up.
    if (!std::isfinite(ref_r) || r < ref_r - std::max(1e-3 * ref_r, 0.1 * tol_m)) {
      ref_r = r;
      since_progress = 0;
    } else if (++since_progress >= config_.stall_iterations) {
      if (try_table(std::numeric_limits<double>::infinity())) continue;
      break;
    }
    Eigen::Matrix<double, 6, 1> v0 = Eigen::Matrix<double, 6, 1>::Zero();
    v0.head<3>() = r > max_step_m ? e * (max_step_m / r) : e;
    WdlsConfig wdls = config_.wdls;
    wdls.penalty_gain *= std::min(1.0, r / (config_.penalty_fade_mm * 1e-3));
    const Joints dq = WdlsStep(model_, wdls, jr.J_B, q, v0);
    const Joints q_next = ProjectToLimits(model_, q + dq);
    // Motion the step predicts once the limits have cut it, against the motion asked for.
    const Eigen::Vector3d predicted = jr.J_B.topRows<3>() * (q_next - q);
    const double denom = predicted.norm() * v0.head<3>().norm();
    const double cosine = denom > 0.0 ? predicted.dot(v0.head<3>()) / denom : -1.0;
    if (cosine < config_.cosine_threshold && try_table(r)) continue;
    q = q_next;
  }
  out.iterations = it;
  out.residual = best_r;
  // The best q is valid by construction (projected or a valid table sample).
  out.q = ProjectToLimits(model_, out.q);
  return out;
}

}  // namespace ctcr::robot
