#include "controller/command_path.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "robot/joint_limits.h"

namespace ctcr::controller {

robot::Joints HomeLeg(const robot::CtcrModel& model, const robot::Joints& q_measured,
                      const robot::Joints& q_home) {
  // Translations within this of home count as retracted: below the
  // controller's motion-done tolerance (0.2 mm), so the turn follows.
  constexpr double kRetractedM = 0.1e-3;
  if (!q_measured.allFinite() || (q_measured.tail<3>() - q_home.tail<3>()).cwiseAbs().maxCoeff() <= kRetractedM)
    return q_home;
  robot::Joints q = q_measured;
  q.tail<3>() = q_home.tail<3>();
  return robot::ProjectToLimits(model, q);
}

CommandResult ToJointTargets(const robot::HybridIk& ik, const CommandRequest& r,
                             robot::FkState* fk_state) {
  const robot::CtcrModel& model = ik.model();
  if (!robot::IsValid(model, r.q_hold))
    throw std::invalid_argument("ToJointTargets: q_hold is outside the joint limits");
  if (!robot::IsValid(model, r.q_home))
    throw std::invalid_argument("ToJointTargets: q_home is outside the joint limits");

  CommandResult out;
  out.q_target = r.q_hold;
  switch (r.command.kind) {
    case CommandKind::kHold: return out;
    case CommandKind::kGoHome: out.q_target = HomeLeg(model, r.q_measured, r.q_home); return out;
    case CommandKind::kStep: break;
  }
  const bool finite = r.q_measured.allFinite() && r.p_B_tip_model.allFinite() &&
                      r.command.direction_B.allFinite() && std::isfinite(r.command.step_m);
  if (!finite) {
    out.ok = false;
    out.problem = "non-finite joints, tip or command";
    return out;
  }
  robot::IkRequest req;
  req.p_B_target = r.p_B_tip_model + r.command.direction_B * r.command.step_m;
  req.q_current = robot::ProjectToLimits(model, r.q_measured);
  out.ik_attempted = true;
  out.ik = ik.Solve(req, fk_state);
  if (!out.ik.converged && !(out.ik.residual <= r.max_residual_m)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "IK residual %.3f mm after %d iterations", out.ik.residual * 1e3,
                  out.ik.iterations);
    out.ok = false;
    out.problem = buf;
    return out;
  }
  // IkResult::q is valid by contract; the projection makes that independent of it.
  robot::Joints q = out.ik.q;
  if (!robot::IsValid(model, q)) q = robot::ProjectToLimits(model, q);
  if (!q.allFinite() || !robot::IsValid(model, q)) {
    out.ok = false;
    out.problem = "IK returned joints outside the limits";
    return out;
  }
  out.q_target = q;
  return out;
}

}  // namespace ctcr::controller
