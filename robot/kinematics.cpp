#include "robot/kinematics.h"

#include "robot/detail/backbone.h"
#include "robot/detail/shooting.h"

namespace ctcr::robot {

FkResult SolveFk(const CtcrModel& model, const Joints& q, FkState* state, FkOutput output) {
  FkState local;
  FkState* st = state ? state : &local;
  detail::Layout layout;
  detail::MakeLayout(model, q, nullptr, &layout);
  std::vector<detail::Node> nodes;
  const bool want_backbone = output == FkOutput::kBackbone;
  if (want_backbone) nodes.reserve(2 * layout.n + 16);
  const detail::ShootingResult sr =
      detail::SolveShooting(model, layout, q, st, want_backbone ? &nodes : nullptr);
  FkResult res;
  res.converged = sr.converged;
  res.residual = sr.residual;
  res.iterations = sr.iterations;
  // Remove the RK4 drift from orthonormality before handing out a rotation.
  res.X_B_tip.linear() = Eigen::Quaterniond(sr.ivp.R_tip).normalized().toRotationMatrix();
  res.X_B_tip.translation() = sr.ivp.p_tip;
  if (want_backbone) detail::SampleBackbone(model, layout.seg.data(), layout.n, layout.s_tip, nodes, &res.backbone);
  return res;
}

}  // namespace ctcr::robot
