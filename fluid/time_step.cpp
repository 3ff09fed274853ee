// One world step of the fluid (Solver::Run): sub-steps of an adaptive CFL dt until the
// world step is covered, each a fixed list of stages (SubStep):
//   1. sort particles by grid cell, neighbour lists with kernel gradients (reused by
//      every later pass of the sub-step), wall contacts per particle;
//   2. density and the DFSPH factor;
//   3. divergence solve (velocity made divergence-free);
//   4. gravity, viscosity, surface tension, wall terms, adhesion, sink draw;
//   5. density solve (predicted density = rest density), warm-started from the
//      last sub-step's pressure;
//   6. move, keep particles out of solids, remove at sinks, emit at sources.
// After the last sub-step, particles that fell off every body spill.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

namespace {
Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1 - t) * a.translation() + t * b.translation();
  const Eigen::Quaterniond qa(a.rotation()), qb(b.rotation());
  X.linear() = qa.slerp(t, qb).toRotationMatrix();
  return X;
}
}  // namespace

StepResult Solver::Run() {
  StepResult res;
  const double T = in_.dt_s;
  const int nb = m_.body_count();
  impulses_.assign(nb + 1, BodyLoad{});
  // Distance bounds carry over only where this step starts at the last step's end pose.
  if (!s_.has_prev || int(s_.prev_bodies.size()) != nb) w_->body_lb.clear();
  double t = 0.0;
  double dt_sum = 0.0;
  res.min_dt_s = std::numeric_limits<double>::infinity();
  bool finite = true;
  double vmax = MaxSpeed(&finite);
  if (!finite) {
    res.status = FluidStatus::kNaN;
    res.message = "non-finite position or velocity at step start";
  }
  while (res.status == FluidStatus::kOk && t < T * (1.0 - 1e-12)) {
    const double dt = SubStepDt(t, T, vmax);
    res.particle_substeps += N();
    const SubStepCounts k = SubStep(dt);
    res.solver_iterations += k.iterations;
    res.divergence_iterations += k.divergence_iterations;
    res.max_solver_iterations_hit += k.unconverged;
    s_.warning_count += k.unconverged;
    res.wall_projections += k.wall_projections;
    res.removed_this_step += k.removed;
    res.emitted_this_step += k.emitted;
    t += dt;
    s_.time_s += dt;
    s_.last_dt_s = dt;
    ++s_.substep_count;
    ++res.substeps;
    dt_sum += dt;
    res.min_dt_s = std::min(res.min_dt_s, dt);
    vmax = MaxSpeed(&finite);
    if (!finite) {
      res.status = FluidStatus::kNaN;
      res.message = "non-finite position or velocity at t = " + std::to_string(s_.time_s) + " s";
    } else if (vmax > p_.blowup_speed_m_per_s) {
      res.status = FluidStatus::kBlowup;
      res.message = "speed " + std::to_string(vmax) + " m/s exceeds blowup_speed_m_per_s " +
                    std::to_string(p_.blowup_speed_m_per_s) + " at t = " + std::to_string(s_.time_s) + " s";
    }
  }
  if (res.status == FluidStatus::kOk) res.spilled_this_step = Spill();
  EndWorldStep(nb, s_, in_);
  Finish(T, dt_sum, vmax, &res);
  return res;
}

// The stages of one sub-step of dt (the poses start_ and end_ set).
Solver::SubStepCounts Solver::SubStep(double dt) {
  SortAndNeighbours();
  Contacts(start_);
  DensityAndFactor();
  const SolveResult div = PressureSolve(true, dt);
  NonPressure(dt);
  SinkDraw();
  const SolveResult den = PressureSolve(false, dt);
  SubStepCounts k;
  k.iterations = div.iterations + den.iterations;
  k.divergence_iterations = div.iterations;
  k.unconverged = int(!div.converged) + int(!den.converged);
  k.wall_projections = Integrate(dt, end_);
  k.removed = SinkRemove(dt);
  k.emitted = Emit(dt);
  return k;
}

// The next sub-step from t of the world step T: CFL on the fastest particle or wall,
// the viscous and the capillary step, the rest of the world step split evenly; and
// the poses at its start and end (start_, end_).
double Solver::SubStepDt(double t, double T, double vmax) {
  const int nb = m_.body_count();
  const double remain = T - t;
  double vwall = 0.0;
  SetPoses(t / T, &start_);
  // A turning body's wall moves at v + w x r where the liquid is: bounded by |w| times the
  // farthest particle from its origin (not measured when nothing turns).
  for (int b = 0; b < nb; ++b) {
    const double w = start_.w_W[b].norm();
    vwall = std::max(vwall, start_.v_W[b].norm() + (w > 0.0 ? w * FarthestParticleM(b) : 0.0));
  }
  for (const auto& c : start_.capsules) vwall = std::max(vwall, c.v_W.norm());
  const double vref = std::max({vmax, vwall, 1e-9});
  double dt = std::clamp(std::min({p_.cfl_number * p_.particle_spacing_m / vref, m_.dt_viscous_s_,
                                   m_.dt_capillary_s_}),
                         p_.dt_min_s, p_.dt_max_s);
  const double pieces = std::ceil(remain / dt - 1e-9);
  dt = remain / std::max(pieces, 1.0);
  SetPoses((t + dt) / T, &end_);
  return dt;
}

// The world step's result from its sums: counts, mean dt, the last sub-step's density
// errors, the loads averaged over the step.
void Solver::Finish(double T, double dt_sum, double vmax, StepResult* res) {
  const int nb = m_.body_count();
  res->particles = N();
  res->removed_total = s_.removed_count;
  res->mean_dt_s = res->substeps ? dt_sum / res->substeps : 0.0;
  if (res->substeps == 0) res->min_dt_s = 0.0;
  res->mean_density_error = mean_err_;
  res->max_density_error = max_err_;
  res->max_speed_m_per_s = vmax;
  res->body_loads.resize(nb);
  for (int b = 0; b <= nb; ++b) {
    BodyLoad l{impulses_[b].force_W / T, impulses_[b].torque_W / T};
    if (b < nb) res->body_loads[b] = l;
    else res->capsule_load = l;
  }
}

void Solver::SetPoses(double frac, Poses* out) {
  const int nb = m_.body_count();
  out->X_W_body.resize(nb);
  out->X_body_W.resize(nb);
  out->v_W.resize(nb);
  out->w_W.resize(nb);
  for (int b = 0; b < nb; ++b) {
    const BoundaryPose cur = in_.bodies.empty() ? BoundaryPose{} : in_.bodies[b];
    const BoundaryPose prev = s_.has_prev && b < int(s_.prev_bodies.size()) ? s_.prev_bodies[b] : cur;
    out->X_W_body[b] = Interpolate(prev.X_W_body, cur.X_W_body, frac);
    out->X_body_W[b] = out->X_W_body[b].inverse();
    out->v_W[b] = (1 - frac) * prev.v_W + frac * cur.v_W;
    out->w_W[b] = (1 - frac) * prev.w_W + frac * cur.w_W;
  }
  out->capsules = in_.capsules;
  if (s_.has_prev && s_.prev_capsules.size() == in_.capsules.size()) {
    for (size_t c = 0; c < in_.capsules.size(); ++c) {
      const Capsule& a = s_.prev_capsules[c];
      Capsule& o = out->capsules[c];
      o.a_W = (1 - frac) * a.a_W + frac * o.a_W;
      o.b_W = (1 - frac) * a.b_W + frac * o.b_W;
    }
  }
}

double Solver::FarthestParticleM(int b) const {
  const Eigen::Vector3d o = start_.X_W_body[b].translation();
  double r2 = 0.0;  // a maximum: the same in any order
  for (int64_t i = 0; i < N(); ++i)
    r2 = std::max(r2, (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - o).squaredNorm());
  return std::sqrt(r2);
}

double Solver::MaxSpeed(bool* finite) {
  const int64_t chunks = Chunks();
  w_->partial.assign(chunks, 0.0);
  For([&](int64_t i0, int64_t i1, int64_t c) {
    double v2 = 0.0;
    for (int64_t i = i0; i < i1; ++i) {
      const double s2 = s_.vx[i] * s_.vx[i] + s_.vy[i] * s_.vy[i] + s_.vz[i] * s_.vz[i];
      const double pos = s_.x[i] + s_.y[i] + s_.z[i];
      if (!std::isfinite(s2) || !std::isfinite(pos)) v2 = std::numeric_limits<double>::infinity();
      else v2 = std::max(v2, s2);
    }
    w_->partial[c] = v2;
  });
  const double v2 = MaxPartials(chunks);
  *finite = std::isfinite(v2);
  return std::sqrt(v2);
}

}  // namespace ctcr::fluid::detail
