// ctcr::fluid's public entry points (fluid.h): the state and its particle columns, the
// world step (Step: checks, sleep, then detail::Solver::Run), relaxation, and the
// particle exchange. DFSPH (Bender and Koschier 2017) with analytic wall volumes from
// baked SDFs; the solver's stages, one per file, are listed in detail/solver.h and
// fluid/README.md ("Layout").

#include "fluid/fluid.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "fluid/detail/sleep.h"
#include "fluid/detail/solver.h"
#include "fluid/detail/parallel_for.h"

namespace ctcr::fluid {

const char* ToString(FluidStatus s) {
  switch (s) {
    case FluidStatus::kOk: return "ok";
    case FluidStatus::kNaN: return "nan";
    case FluidStatus::kBlowup: return "blowup";
  }
  return "?";
}

namespace detail {

Workspace& WorkspaceWithPool(FluidState& s, int threads) {
  if (!s.work.ptr) s.work.ptr = std::make_unique<Workspace>();
  Workspace& w = *s.work.ptr;
  if (!w.pool || w.threads != threads) {
    w.pool = std::make_unique<ThreadPool>(threads);
    w.threads = threads;
  }
  return w;
}

WorkspaceHandle::WorkspaceHandle() = default;
WorkspaceHandle::~WorkspaceHandle() = default;
WorkspaceHandle::WorkspaceHandle(const WorkspaceHandle&) {}
WorkspaceHandle& WorkspaceHandle::operator=(const WorkspaceHandle&) {
  ptr.reset();
  return *this;
}
WorkspaceHandle::WorkspaceHandle(WorkspaceHandle&&) noexcept = default;
WorkspaceHandle& WorkspaceHandle::operator=(WorkspaceHandle&&) noexcept = default;

void AppendParticle(FluidState& s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W) {
  s.x.push_back(p_W.x()); s.y.push_back(p_W.y()); s.z.push_back(p_W.z());
  s.vx.push_back(v_W.x()); s.vy.push_back(v_W.y()); s.vz.push_back(v_W.z());
  s.pressure_pa.push_back(0.0);
  if (!s.mass_fraction.empty()) s.mass_fraction.push_back(1.0);
  if (!s.density_kg_per_m3.empty())
    s.density_kg_per_m3.push_back(std::numeric_limits<double>::quiet_NaN());
}

// Keeps, in order, the rows of every column that `remove` does not flag.
void KeepUnflagged(const std::vector<std::vector<double>*>& cols, const std::vector<char>& remove) {
  int64_t o = 0;
  for (int64_t i = 0; i < int64_t(remove.size()); ++i) {
    if (remove[i]) continue;
    for (auto* a : cols) (*a)[o] = (*a)[i];
    ++o;
  }
  for (auto* a : cols) a->resize(o);
}

void EndWorldStep(int body_count, FluidState& s, const StepInputs& in) {
  ++s.step_count;
  s.prev_bodies = in.bodies.empty() ? std::vector<BoundaryPose>(body_count) : in.bodies;
  s.prev_capsules = in.capsules;
  s.has_prev = true;
}

void ParallelFor(const FluidModel& model, FluidState& state, int64_t n,
                 const std::function<void(int64_t, int64_t)>& fn) {
  if (n <= 0) return;
  Workspace& w = WorkspaceWithPool(state, model.params().thread_count);
  w.pool->Run((n + kChunk - 1) / kChunk, [&](int64_t c) { fn(c * kChunk, std::min(n, (c + 1) * kChunk)); });
}

}  // namespace detail

FluidState MakeState(const FluidModel& model, const std::vector<Eigen::Vector3d>& p_W) {
  FluidState s;
  const size_t n = p_W.size();
  s.x.resize(n); s.y.resize(n); s.z.resize(n);
  s.vx.assign(n, 0.0); s.vy.assign(n, 0.0); s.vz.assign(n, 0.0);
  s.pressure_pa.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    s.x[i] = p_W[i].x(); s.y[i] = p_W[i].y(); s.z[i] = p_W[i].z();
  }
  s.initial_count = static_cast<int64_t>(n);
  return s;
}

double VolumeM3(const FluidModel& model, const FluidState& state) {
  return double(state.size()) * model.particle_volume_m3();
}

void ExchangeParticles(FluidState& s, const std::vector<char>& remove,
                       const std::vector<Eigen::Vector3d>& add_W) {
  const int64_t n = s.size();
  if (!remove.empty() && int64_t(remove.size()) != n)
    throw std::invalid_argument("ExchangeParticles: remove has " + std::to_string(remove.size()) +
                                " flags for " + std::to_string(n) + " particles");
  std::vector<std::vector<double>*> cols = {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.pressure_pa};
  if (!s.mass_fraction.empty()) cols.push_back(&s.mass_fraction);
  if (!remove.empty()) detail::KeepUnflagged(cols, remove);
  for (const Eigen::Vector3d& p : add_W) detail::AppendParticle(s, p, Eigen::Vector3d::Zero());
  if (s.size() != n || !add_W.empty()) {
    s.asleep = false;  // the pool changed: it is stepped again, and stays awake
    s.stirred = true;
    s.density_kg_per_m3.clear();  // a diagnostic of the last sub-step; the next refills it
    if (s.work.ptr) s.work.ptr->body_lb.clear();  // moved particles: no distance bound yet
  }
}

void RelaxSeededState(const FluidModel& model, FluidState& state, int steps, double dt_s,
                      const std::vector<BoundaryPose>& bodies) {
  StepInputs in;
  in.dt_s = dt_s;
  in.bodies = bodies;
  in.gravity_scale = 0.0;
  for (int k = 0; k < steps; ++k) {
    const StepResult r = Step(model, state, in);
    if (r.status != FluidStatus::kOk)
      throw std::runtime_error("RelaxSeededState: step " + std::to_string(k) + " of " +
                               std::to_string(steps) + " ended " + ToString(r.status) + ": " +
                               r.message);
    std::fill(state.vx.begin(), state.vx.end(), 0.0);
    std::fill(state.vy.begin(), state.vy.end(), 0.0);
    std::fill(state.vz.begin(), state.vz.end(), 0.0);
  }
  std::fill(state.pressure_pa.begin(), state.pressure_pa.end(), 0.0);
  state.time_s = 0.0;
  state.step_count = state.substep_count = state.warning_count = 0;
  state.has_prev = false;
}

StepResult Step(const FluidModel& model, FluidState& state, const StepInputs& inputs) {
  if (!(inputs.dt_s > 0.0))
    throw std::invalid_argument("StepInputs.dt_s must be > 0, got " + std::to_string(inputs.dt_s));
  if (!inputs.bodies.empty() && static_cast<int>(inputs.bodies.size()) != model.body_count())
    throw std::invalid_argument("StepInputs.bodies has " + std::to_string(inputs.bodies.size()) +
                                " poses, the model has " + std::to_string(model.body_count()) +
                                " bodies");
  detail::CheckSinksAndSources(inputs);
  const FluidParams& p = model.params();
  // A stirred pool never sleeps again, so it skips the reach test (a pass over the particles).
  const bool sleeps = p.sleep_speed_m_per_s > 0.0 && !state.stirred;
  const bool disturbed = sleeps && detail::Disturbed(model, state, inputs);  // before the step moves it
  // The first step and relaxation steps count as disturbed but stir nothing.
  if (disturbed && state.has_prev && inputs.gravity_scale == 1.0) state.stirred = true;
  if (sleeps && state.asleep && !disturbed) return detail::HoldStill(model, state, inputs);
  state.asleep = false;
  detail::Solver solver(model, state, inputs);
  StepResult r = solver.Run();
  if (sleeps) detail::MaybeFallAsleep(p, state, r, disturbed, inputs.dt_s);
  return r;
}

}  // namespace ctcr::fluid
