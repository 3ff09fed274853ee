// Sleep, as Bullet deactivates a body (FluidParams::sleep_speed_m_per_s): a pool that
// nothing but gravity could move, and whose fastest particle stayed under the sleep
// speed for sleep_after_s, is held still (its time advances, nothing moves) until a
// capsule, a sink's draw, a source or a moving body comes near (Step, fluid.cpp).

#include "fluid/detail/sleep.h"

#include <algorithm>

#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

namespace {
// A sleeping pool wakes when a capsule or a sink's draw comes within this many support
// radii of its box: it is stepped again before anything touches it.
constexpr double kWakeSupports = 2.0;
}  // namespace

// Whether anything but gravity could move the pool this step: a capsule or a sink's
// draw (2 capture radii) in reach of the particles' box, an emitting source, a body
// that moved or moves, particles fading out, or no step before this one to compare with.
bool Disturbed(const FluidModel& model, const FluidState& s, const StepInputs& in) {
  if (in.gravity_scale != 1.0 || !s.has_prev || !s.mass_fraction.empty()) return true;
  for (const Source& src : in.sources)
    if (src.enabled) return true;
  const int nb = model.body_count();
  if (!in.bodies.empty()) {
    if (int(s.prev_bodies.size()) != nb) return true;
    for (int b = 0; b < nb; ++b) {
      const BoundaryPose& now = in.bodies[b];
      if (!now.v_W.isZero(0.0) || !now.w_W.isZero(0.0) ||
          (now.X_W_body.matrix().array() != s.prev_bodies[b].X_W_body.matrix().array()).any())
        return true;
    }
  }
  if (s.size() == 0) return false;
  Eigen::Vector3d lo = s.position(0), hi = lo;
  for (int64_t i = 1; i < s.size(); ++i) {
    const Eigen::Vector3d q = s.position(i);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double reach = kWakeSupports * model.support_radius_m();
  // Whether the box [a, b] grown by r overlaps the particles' box.
  const auto near = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    return ((a.array() - r) <= hi.array()).all() && ((b.array() + r) >= lo.array()).all();
  };
  for (const Capsule& c : in.capsules) {
    const double r = c.radius_m + reach + c.v_W.norm() * in.dt_s;
    if (near(c.a_W.cwiseMin(c.b_W), c.a_W.cwiseMax(c.b_W), r)) return true;
  }
  for (const Sink& k : in.sinks) {
    const double r = k.draw_reach_m() + reach;
    if (k.enabled && near(k.position_W, k.position_W, r)) return true;
  }
  return false;
}

// A sleeping step: time passes, the poses are remembered, nothing moves.
StepResult HoldStill(const FluidModel& model, FluidState& s, const StepInputs& in) {
  StepResult r;
  r.asleep = true;
  r.particles = s.size();
  r.removed_total = s.removed_count;
  r.body_loads = s.asleep_loads;  // one per body: the loads of a stepped step
  s.time_s += in.dt_s;
  EndWorldStep(model.body_count(), s, in);
  return r;
}

// After a stepped world step: an unstirred pool that stayed still long enough falls asleep.
void MaybeFallAsleep(const FluidParams& p, FluidState& s, const StepResult& r, bool disturbed,
                     double dt_s) {
  const bool still = !disturbed && r.status == FluidStatus::kOk &&
                     r.removed_this_step == 0 && r.emitted_this_step == 0 &&
                     r.max_speed_m_per_s < p.sleep_speed_m_per_s;
  s.quiet_s = still ? s.quiet_s + dt_s : 0.0;
  if (!still || s.quiet_s < p.sleep_after_s - 1e-12) return;
  s.asleep = true;
  std::fill(s.vx.begin(), s.vx.end(), 0.0);
  std::fill(s.vy.begin(), s.vy.end(), 0.0);
  std::fill(s.vz.begin(), s.vz.end(), 0.0);
  s.asleep_loads = r.body_loads;
}

}  // namespace ctcr::fluid::detail
