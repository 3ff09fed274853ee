#include "robot/jacobian.h"

#include <Eigen/LU>

#include "robot/detail/shooting.h"
#include "robot/joint_limits.h"

namespace ctcr::robot {

namespace {

// Tip motion from a to b as (dp, rotation vector), small-angle vee of R_b R_a^T.
Eigen::Matrix<double, 6, 1> TipDelta(const detail::IvpResult& a, const detail::IvpResult& b) {
  Eigen::Matrix<double, 6, 1> d;
  d.head<3>() = b.p_tip - a.p_tip;
  const Eigen::Matrix3d A = b.R_tip * a.R_tip.transpose();
  d[3] = 0.5 * (A(2, 1) - A(1, 2));
  d[4] = 0.5 * (A(0, 2) - A(2, 0));
  d[5] = 0.5 * (A(1, 0) - A(0, 1));
  return d;
}

// Joint columns by central differences: near coinciding tube ends the second
// derivative of the tip reaches ~10 per m while the column itself is ~1e-3, so a
// forward difference would be off by 1e-4 relative. h = 1e-6 keeps h^2 f''' and
// round-off (eps * 0.1 m / h) near 1e-10. The torsion columns are smooth:
// forward differences. Betas stay within 1 um of valid joints.
constexpr double kStepAlphaRad = 1e-6;
constexpr double kStepBetaM = 1e-6;
constexpr double kStepUzPerM = 1e-7;

}  // namespace

JacobianResult ComputeTipJacobian(const CtcrModel& model, const Joints& q, FkState* state) {
  FkState local;
  FkState* st = state ? state : &local;
  detail::Layout L0;
  detail::MakeLayout(model, q, nullptr, &L0);
  const detail::ShootingResult sr = detail::SolveShooting(model, L0, q, st, nullptr);
  JacobianResult out;
  out.converged = sr.converged;
  out.residual = sr.residual;
  out.X_B_tip.linear() = Eigen::Quaterniond(sr.ivp.R_tip).normalized().toRotationMatrix();
  out.X_B_tip.translation() = sr.ivp.p_tip;
  if (!sr.converged) return out;

  const Eigen::Vector3d uz0 = st->uz0_per_m;
  Eigen::Matrix<double, 6, 6> dT_dq;
  Eigen::Matrix<double, 3, 6> dr_dq;
  Eigen::Matrix<double, 6, 3> dT_du;
  Eigen::Matrix3d dr_du;
  detail::Layout Lj;
  detail::IvpResult rj;
  detail::IvpResult rm;
  auto integrate = [&](const Joints& qx, detail::IvpResult* r) {
    detail::MakeLayout(model, qx, &L0, &Lj);
    detail::Integrate(model, Lj, qx, uz0, r, nullptr);
  };
  for (int j = 0; j < 6; ++j) {
    const double h = j < 3 ? kStepAlphaRad : kStepBetaM;
    Joints qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    // On a joint limit where two tube ends coincide the tip has a kink (it is
    // the farthest end): differentiate one-sided, into the valid side, with
    // the second-order stencil (-3 f0 + 4 f(h) - f(2h)) / 2h.
    const bool plus_ok = j < 3 || IsValid(model, qp, 0.0);
    const bool minus_ok = j < 3 || IsValid(model, qm, 0.0);
    if (plus_ok == minus_ok) {
      integrate(qp, &rj);
      integrate(qm, &rm);
      dT_dq.col(j) = TipDelta(rm, rj) / (2 * h);
      dr_dq.col(j) = (rj.residual - rm.residual) / (2 * h);
    } else {
      const double hs = plus_ok ? h : -h;
      Joints q2 = q;
      q2[j] += 2 * hs;
      integrate(plus_ok ? qp : qm, &rj);
      integrate(q2, &rm);
      dT_dq.col(j) = (4 * TipDelta(sr.ivp, rj) - TipDelta(sr.ivp, rm)) / (2 * hs);
      dr_dq.col(j) = (4 * (rj.residual - sr.ivp.residual) - (rm.residual - sr.ivp.residual)) / (2 * hs);
    }
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d u = uz0;
    u[k] += kStepUzPerM;
    detail::Integrate(model, L0, q, u, &rj, nullptr);
    dT_du.col(k) = TipDelta(sr.ivp, rj) / kStepUzPerM;
    dr_du.col(k) = (rj.residual - sr.ivp.residual) / kStepUzPerM;
  }
  st->integrations += 15;
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(dr_du);
  // Implicit function theorem: the base torsions move so the distal ends stay torque free.
  out.J_B = dT_dq - dT_du * lu.solve(dr_dq);
  st->dres_duz0 = dr_du;  // fresh chord Jacobian for the next warm solve
  st->has_jacobian = true;
  return out;
}

}  // namespace ctcr::robot
