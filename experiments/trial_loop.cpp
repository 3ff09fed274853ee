#include "experiments/trial_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <future>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include "controller/controller.h"
#include "experiments/faults.h"
#include "experiments/frame_thread.h"
#include "experiments/load_cell_scale.h"
#include "robot/joint_limits.h"
#include "robot/lookup_table.h"
#include "scenes/scenario.h"

namespace ctcr::experiments {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

controller::CameraCalibration Calibration(const engine::World& w) {
  const auto& k = w.camera().intrinsics;
  controller::CameraCalibration c;
  c.width = k.width;
  c.height = k.height;
  c.fx = k.fx;
  c.fy = k.fy;
  c.cx = k.cx;
  c.cy = k.cy;
  c.X_B_camera = w.X_B_camera();
  const auto& g = w.config().fluid.gravity_m_per_s2;
  const Eigen::Vector3d g_W(g[0], g[1], g[2]);
  if (g_W.norm() > 0.0) c.gravity_B = w.X_W_B_nominal().linear().transpose() * g_W.normalized();
  return c;
}

controller::Frame ToFrame(engine::render::RenderOutput&& out, double stamp_s) {
  controller::Frame f;
  f.width = out.width;
  f.height = out.height;
  f.rgb = std::move(out.rgb);
  f.depth_m = std::move(out.depth_m);
  f.stamp_s = stamp_s;
  return f;
}

std::string TubeName(engine::CollisionTube t) { return engine::ToString(t); }

/// The tip's pixel in the camera image (for the fault injector's hole at the tip), or
/// nullopt behind the camera.
std::optional<Eigen::Vector2d> TipPixel(const engine::World& w) {
  const Eigen::Vector3d p_C = w.camera().X_W_camera.inverse() * w.p_W_tip();
  if (!(p_C.z() > 0.0)) return std::nullopt;
  return engine::render::Project(w.camera().intrinsics, p_C);
}

/// The scenario with the trial's seeded placement jitter applied.
scenes::ScenarioSpec JitteredScenario(const TrialConfig& cfg, const TrialSpec& spec) {
  scenes::ScenarioSpec s = scenes::LoadScenario(spec.scenario);
  if (spec.placement < 0 || spec.placement >= int(s.placements.size()))
    throw std::invalid_argument("trial " + spec.trial_id + ": placement " +
                                std::to_string(spec.placement) + " is out of range [0, " +
                                std::to_string(int(s.placements.size()) - 1) + "]");
  std::mt19937_64 rng(spec.seed);
  auto& p = s.placements[spec.placement];
  p.yaw_deg += cfg.placement_yaw_deg;  // + 0.0 leaves a placement bit for bit
  for (int i = 0; i < 2; ++i) p.offset_mm[i] += cfg.placement_offset_mm[i];
  for (int i = 0; i < 2; ++i)
    p.offset_mm[i] += cfg.placement_jitter_mm * (2.0 * robot::UniformUnit(rng) - 1.0);
  return s;
}

/// One world step's work (its length is StateWork::world_steps = 1), kept aside until
/// the controller state it belongs to is known.
struct StepCount {
  StateWork work;
};

double GravityMagnitude(const engine::World& w) {
  const auto& g = w.config().fluid.gravity_m_per_s2;
  return Eigen::Vector3d(g[0], g[1], g[2]).norm();
}

/// The sink's count in grams: the particles it removed and the film it drew.
double SinkRemovedGrams(const engine::World& w) {
  const engine::LiquidAccount a = w.liquid();
  const double particles =
      double(a.removed_particles) + double(a.film_removed_parcels) / double(a.parcels_per_particle);
  return particles * w.fluid_model().particle_mass_kg() * 1e3;
}

std::shared_ptr<const robot::LookupTable> LoadTable(const TrialConfig& config, const engine::World& world) {
  fs::create_directories(config.table_cache_dir);
  std::ostringstream key;
  key << std::hex << robot::LookupTable::Key(world.nominal_model(), config.table);
  return std::make_shared<const robot::LookupTable>(robot::LookupTable::LoadOrBuild(
      world.nominal_model(), config.table,
      (fs::path(config.table_cache_dir) / ("table-" + key.str() + ".bin")).string()));
}

/// The world at a frame's time, for the timeline.
TimelineSample SampleWorld(const engine::World& world, std::int64_t world_steps) {
  TimelineSample s;
  s.step = world_steps;
  s.t_s = StepsToSeconds(world_steps, world.dt_s());
  s.removed_fraction = world.liquid().removed_fraction();
  const Eigen::Vector3d tip = world.p_W_tip();
  for (int i = 0; i < 3; ++i) s.p_W_tip_m[i] = tip[i];
  s.min_clearance_m = world.ClearanceM();
  s.contact_force_N = 0.0;
  for (const engine::TubeContact& c : world.last_step().contacts) s.contact_force_N += c.f_W.norm();
  return s;
}

/// One step's work as the record counts it.
StepCount CountStep(const engine::WorldStepInfo& info, const engine::World& world, double wall_s) {
  return {{.fluid_substeps = info.fluid.substeps,
           .fluid_particle_substeps = info.fluid.particle_substeps,
           .solver_iterations = info.fluid.solver_iterations,
           .fluid_asleep_s = info.fluid.asleep ? world.dt_s() : 0.0,
           .world_step_wall_s = wall_s,
           .world_steps = 1}};
}

std::map<std::string, std::int64_t> FaultCountsOf(const FaultInjector& faults) {
  const FaultCounts& f = faults.counts();
  return {{"dropped_frames", f.dropped_frames},
          {"late_frames", f.late_frames},
          {"depth_hole_frames", f.depth_hole_frames},
          {"tip_hole_frames", f.tip_hole_frames},
          {"noisy_frames", f.noisy_frames},
          {"frozen_joint_frames", f.frozen_joint_frames}};
}

// One run of the loop: the world, the controller and what the record gathers.
class TrialLoop {
 public:
  TrialLoop(const TrialConfig& cfg, const TrialSpec& spec, const ProgressFn& progress, const LoopHooks& hooks);
  TrialRecord Run();

 private:
  // The frame being rendered and decided on the frame thread while the world
  // steps on. Its command is due only controller_latency_s later, and a
  // decision outside Homing cannot finish the trial (controller::MayFinish),
  // so the record is the same as when every frame is decided before the next
  // world step: the steps meanwhile are kept aside and counted to the state
  // the decision enters.
  struct PendingFrame {
    double t_s = 0.0;
    TimelineSample sample;
    controller::Decision decision;
    std::future<void> done;
    std::vector<StepCount> steps;
  };

  bool CompleteFrame();  // the pending decision into the loop; true once the suction finished
  bool StartFrame(double t);  // true where the trial finished at once (no overlap)
  bool StepWorld();           // false where the fluid failed
  void Finish();
  void CountToState(const StepCount& c) { rec_.state_work[state_] += c.work; }

  TrialConfig config_;
  const ProgressFn& progress_;
  const LoopHooks& hooks_;
  TrialRecord rec_;
  engine::World world_;
  controller::Controller ctrl_;
  // Only with a fault on: a plan without faults runs the loop exactly as before.
  std::optional<FaultInjector> faults_;
  double next_frame_t_ = 0.0, next_progress_t_ = 0.0;
  // Commands in flight: each reaches the actuators controller_latency_s after its frame.
  std::deque<std::pair<double, robot::Joints>> in_flight_;
  std::string state_;
  std::vector<std::pair<double, std::string>> state_changes_;
  double controller_wall_s_ = 0.0;
  int controller_steps_ = 0;
  TrialWarnings warnings_;
  LoadCellScale load_cell_;
  std::uint64_t frame_no_ = 0;
  double max_force_N_ = 0.0;
  // Simulated time is counted in world steps (world.time_s() sums dt,
  // 15.135999999998777 s for 3,784 steps of 4 ms); the record's times are steps x dt.
  std::int64_t world_steps_ = 0;
  std::optional<PendingFrame> pending_;
  // Last, after everything its jobs touch: unwinding waits here for the job in flight.
  FrameThread frames_;
};

TrialConfig WithSensorSeed(TrialConfig c, const TrialSpec& spec) {
  c.world.render.sensor.seed = spec.seed;
  return c;
}

TrialLoop::TrialLoop(const TrialConfig& cfg, const TrialSpec& spec, const ProgressFn& progress,
                     const LoopHooks& hooks)
    : config_(WithSensorSeed(cfg, spec)),
      progress_(progress),
      hooks_(hooks),
      world_(config_.world, JitteredScenario(cfg, spec), spec.placement),
      ctrl_(config_.controller, Calibration(world_), world_.nominal_model(), LoadTable(config_, world_)),
      state_(controller::ToString(ctrl_.state())),
      state_changes_{{0.0, state_}},
      load_cell_(world_.dt_s(), GravityMagnitude(world_)),
      frames_(config_.world.render) {
  rec_.spec = spec;
  if (config_.faults.Any()) faults_.emplace(config_.faults, spec.seed);
  rec_.status = "timeout";
  rec_.reason = "sim-time cap of " + std::to_string(config_.sim_time_cap_s) + " s reached";
}

bool TrialLoop::CompleteFrame() {
  if (!pending_) return false;
  pending_->done.get();  // rethrows the renderer's failure
  const controller::Decision& d = pending_->decision;
  ++controller_steps_;
  in_flight_.emplace_back(pending_->t_s + config_.controller_latency_s, d.q_target);
  const std::string new_state = controller::ToString(d.state);
  if (new_state != state_) {
    state_ = new_state;
    state_changes_.emplace_back(pending_->t_s, state_);
  }
  pending_->sample.state = state_;
  pending_->sample.decision = d.reason;
  pending_->sample.liquid_px = d.detections.liquid_px;
  pending_->sample.liquid_px_around_tip = d.detections.liquid_px_around_tip;
  rec_.timeline.push_back(pending_->sample);
  for (const StepCount& c : pending_->steps) CountToState(c);
  pending_.reset();
  if (!ctrl_.finished()) return false;
  rec_.status = "finished";
  rec_.reason = rec_.timeline.back().decision;
  return true;
}

bool TrialLoop::StartFrame(double t) {
  next_frame_t_ += 1.0 / config_.world.camera_rate_hz;
  engine::render::RenderScene scene = world_.MakeRenderScene();
  scene.noise_stream = frame_no_++;
  pending_.emplace();
  pending_->t_s = t;
  pending_->sample = SampleWorld(world_, world_steps_);
  // A dataset's hook reads the world at the frame's time: no stepping on meanwhile.
  const bool overlap = !hooks_.on_frame && !ctrl_.may_finish_next_step();
  pending_->done = frames_.Run([&, scene = std::move(scene), t, q = world_.joints(),
                                K = world_.camera().intrinsics, X_W_camera = world_.camera().X_W_camera,
                                tip_px = faults_ ? TipPixel(world_) : std::nullopt] {
    engine::render::RenderRequest req;
    req.labels = hooks_.labels;
    engine::render::RenderOutput out = frames_.renderer().Render(scene, K, X_W_camera, req);
    if (hooks_.on_frame) hooks_.on_frame(out, world_);
    controller::Frame frame = ToFrame(std::move(out), t);
    std::optional<FaultDelivery> d;
    if (faults_) d = faults_->Tick(std::move(frame), tip_px, q);
    const auto w0 = Clock::now();  // the controller's own time, for its rate
    pending_->decision = d ? ctrl_.Step(d->frame ? &*d->frame : nullptr, d->q_measured) : ctrl_.Step(&frame, q);
    controller_wall_s_ += std::chrono::duration<double>(Clock::now() - w0).count();
  });
  return !overlap && CompleteFrame();
}

bool TrialLoop::StepWorld() {
  const auto s0 = Clock::now();
  const engine::WorldStepInfo& info = world_.Step();
  ++world_steps_;
  warnings_.fluid_unconverged_solves += info.fluid.max_solver_iterations_hit;
  const StepCount c = CountStep(info, world_, std::chrono::duration<double>(Clock::now() - s0).count());
  const engine::LiquidAccount account = world_.liquid();
  load_cell_.Add(world_.load_cell_N(), account.removed_particles + account.film_removed_parcels > 0);
  if (pending_)
    pending_->steps.push_back(c);
  else
    CountToState(c);
  if (info.collision.in_contact)
    rec_.max_penetration_m = std::max(rec_.max_penetration_m, info.collision.deepest.penetration_m);
  max_force_N_ = std::max(max_force_N_, engine::MaxForceN(info.contacts));
  if (info.fluid.status == fluid::FluidStatus::kOk) return true;
  CompleteFrame();  // cannot finish: the decision was overlapped
  rec_.status = "failed";
  rec_.reason = std::string("fluid ") + fluid::ToString(info.fluid.status) + ": " + info.fluid.message;
  return false;
}

TrialRecord TrialLoop::Run() {
  while (world_.time_s() < config_.sim_time_cap_s) {
    const double t = world_.time_s();
    if (t + 1e-9 >= next_frame_t_) {
      if (CompleteFrame()) break;
      if (StartFrame(t)) break;
    }
    if (pending_ && t + 1e-9 >= pending_->t_s + config_.controller_latency_s)
      if (CompleteFrame()) break;
    while (!in_flight_.empty() && t + 1e-9 >= in_flight_.front().first) {
      world_.SetJointTargets(in_flight_.front().second);
      in_flight_.pop_front();
    }
    if (!StepWorld()) break;
    if (progress_ && world_.time_s() >= next_progress_t_) {
      next_progress_t_ += config_.progress_interval_s;
      progress_({world_.time_s(), state_, world_.liquid().removed_fraction()});
    }
  }
  CompleteFrame();  // the cap came while a frame was decided (never a finishing one)
  Finish();
  if (progress_) progress_({world_.time_s(), state_, world_.liquid().removed_fraction()});
  return std::move(rec_);
}

void TrialLoop::Finish() {
  const double dt_s = world_.dt_s();
  world_.FinishContacts();
  auto state_at = [&](double t) {
    std::string s = state_changes_.front().second;
    for (const auto& [ts, name] : state_changes_)
      if (ts <= t) s = name;
    return s;
  };
  for (const auto& e : world_.contact_log().events()) {
    CollisionEvent c;
    c.start_step = std::llround(e.start_s / dt_s);
    c.end_step = std::llround(e.end_s / dt_s);
    c.t_start_s = StepsToSeconds(*c.start_step, dt_s);
    c.t_end_s = StepsToSeconds(*c.end_step, dt_s);
    c.max_depth_m = e.max_depth_m;
    c.duration_s = e.duration_s;
    c.peak_force_N = e.peak_force_N;
    c.impulse_N_s = e.impulse_N_s;
    c.tube = TubeName(e.tube);
    c.controller_state = state_at(e.start_s);
    rec_.collisions.push_back(c);
  }
  const engine::LiquidAccount end = world_.liquid();
  rec_.liquid_particles = int(end.initial_particles);  // with what a bleeding point added
  rec_.liquid_mL = end.initial_mL();
  rec_.removed_percent = 100.0 * end.removed_fraction();
  if (world_.config().film.enabled) rec_.film_mL = end.film_mL();
  rec_.spilled_mL = end.spilled_mL();
  rec_.load_cell_removed_g = load_cell_.RemovedGrams();
  rec_.sink_removed_g = SinkRemovedGrams(world_);
  rec_.world_steps = world_steps_;
  rec_.world_dt_s = dt_s;
  rec_.execution_time_s = StepsToSeconds(world_steps_, dt_s);
  for (const auto& [name, work] : rec_.state_work)
    rec_.state_durations_s[name] = StepsToSeconds(work.world_steps.value_or(0), dt_s);
  rec_.actions = ctrl_.memory().actions;
  rec_.homing_count = ctrl_.memory().homing_count;
  rec_.ik_table_fallbacks = ctrl_.status().ik_table_fallbacks;
  rec_.max_contact_force_N = max_force_N_;
  rec_.actuator_stalls = world_.actuator_stalls();
  warnings_.world_fk_failures = world_.fk_failures();
  warnings_.controller_fk_failures = ctrl_.status().fk_failures;
  warnings_.ik_failures = ctrl_.status().ik_failures;
  rec_.warnings = warnings_;
  if (faults_) rec_.faults = FaultCountsOf(*faults_);
  rec_.controller_rate_hz = controller_wall_s_ > 0 ? controller_steps_ / controller_wall_s_ : 0.0;
}

}  // namespace

TrialRecord RunLoop(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress,
                    const LoopHooks& hooks) {
  return TrialLoop(config, spec, progress, hooks).Run();
}

}  // namespace ctcr::experiments
