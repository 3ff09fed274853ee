#include "robot/wdls.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>

namespace ctcr::robot {

namespace {

constexpr double kMPerMm = 1e-3;

// Gaps in mm: d = proximal-end gaps (middle-inner, outer-middle), p = distal-end gaps.
struct Gaps {
  double d[2], p[2];
};

Gaps ComputeGaps(const CtcrModel& m, const Joints& q) {
  Gaps g;
  for (int k = 0; k < 2; ++k) {
    g.d[k] = (q[3 + k + 1] - q[3 + k]) / kMPerMm;
    g.p[k] = ((q[3 + k] + m.tube(k).length_m) - (q[3 + k + 1] + m.tube(k + 1).length_m)) / kMPerMm;
  }
  return g;
}

}  // namespace

double TubeEndPenalty(const CtcrModel& m, const WdlsConfig& cfg, const Joints& q) {
  const Gaps g = ComputeGaps(m, q);
  double L = 0.0;
  for (int k = 0; k < 2; ++k)
    L += 1.0 / std::max(g.d[k], cfg.penalty_min_distance_mm) +
         1.0 / std::max(g.p[k], cfg.penalty_min_distance_mm);
  return L;
}

Joints PenaltyDescent(const CtcrModel& m, const WdlsConfig& cfg, const Joints& q) {
  const Gaps g = ComputeGaps(m, q);
  // dL/dbeta in 1/mm^2; a clamped gap contributes no gradient (L is flat there).
  Eigen::Vector3d grad_mm = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2; ++k) {
    if (g.d[k] > cfg.penalty_min_distance_mm) {
      const double dL = -1.0 / (g.d[k] * g.d[k]);  // dL/dd
      grad_mm[k + 1] += dL;                          // d = beta_{k+1} - beta_k
      grad_mm[k] -= dL;
    }
    if (g.p[k] > cfg.penalty_min_distance_mm) {
      const double dL = -1.0 / (g.p[k] * g.p[k]);
      grad_mm[k] += dL;                              // p = beta_k + L_k - beta_{k+1} - L_{k+1}
      grad_mm[k + 1] -= dL;
    }
  }
  Joints v1 = Joints::Zero();
  // v1 in mm per step, the paper's units, then to m.
  v1.tail<3>() = -cfg.penalty_gain * grad_mm * kMPerMm;
  return v1;
}

Joints WdlsStep(const CtcrModel& m, const WdlsConfig& cfg, const TipJacobian& J_B, const Joints& q,
                const Eigen::Matrix<double, 6, 1>& v0_B) {
  // Paper units: task (mm, rad), joints (rad, mm). J_paper = S_task J S_joint^-1.
  Eigen::Matrix<double, 6, 1> s_task, s_joint;
  s_task << 1e3, 1e3, 1e3, 1.0, 1.0, 1.0;
  s_joint << 1.0, 1.0, 1.0, 1e3, 1e3, 1e3;
  const TipJacobian J = s_task.asDiagonal() * J_B * s_joint.cwiseInverse().asDiagonal();
  const Eigen::Matrix<double, 6, 1> v0 = s_task.cwiseProduct(v0_B);
  const Eigen::Matrix<double, 6, 1> v1 = s_joint.cwiseProduct(PenaltyDescent(m, cfg, q));
  const Eigen::Matrix<double, 6, 1> w0 = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(cfg.task_weights.data());
  const Eigen::Matrix<double, 6, 1> w1 = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(cfg.joint_weights.data());
  TipJacobian A = J.transpose() * w0.asDiagonal() * J;
  A.diagonal() += w1;
  const Eigen::Matrix<double, 6, 1> b = J.transpose() * w0.cwiseProduct(v0) + w1.cwiseProduct(v1);
  // A is symmetric positive definite whenever W1 > 0; fall back to a pivoting
  // solve for a user W1 with zeros (the "+" of the paper's pseudo-inverse).
  Eigen::LDLT<TipJacobian> ldlt(A);
  Eigen::Matrix<double, 6, 1> dq_paper;
  if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
    dq_paper = ldlt.solve(b);
  } else {
    dq_paper = A.completeOrthogonalDecomposition().solve(b);
  }
  return s_joint.cwiseInverse().cwiseProduct(dq_paper);
}

}  // namespace ctcr::robot
