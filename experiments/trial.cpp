// The closed loop of one trial (DESIGN.md): the world steps at a fixed dt;
// at the camera rate it renders a frame that the controller turns, after a
// configured sim-time latency, into joint targets. The controller sees only
// frames, the calibration and the joint readings. The frame is rendered and
// decided on a thread of its own while the world steps on (RunLoop).
#include <algorithm>
#include <chrono>
#include <deque>
#include <cmath>
#include <filesystem>
#include <exception>
#include <future>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include "controller/controller.h"
#include "engine/render/dataset_writer.h"
#include "engine/render/renderer.h"
#include "engine/world.h"
#include "experiments/faults.h"
#include "experiments/job_thread.h"
#include "experiments/run_trial.h"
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

std::array<double, 6> JointArray(const robot::Joints& q) {
  std::array<double, 6> a{};
  for (int i = 0; i < 6; ++i) a[i] = q[i];
  return a;
}

std::string TubeName(engine::CollisionTube t) { return engine::ToString(t); }

/// Calibration and joints beside a saved frame.
engine::render::DatasetFrameInfo FrameInfo(const engine::World& w) {
  engine::render::DatasetFrameInfo info;
  info.stamp_s = w.time_s();
  info.intrinsics = w.camera().intrinsics;
  info.X_W_camera = w.camera().X_W_camera;
  info.X_B_camera = w.X_B_camera();
  info.joints = JointArray(w.joints());
  return info;
}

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

/// The renderer on a thread of its own: made, used and destroyed there, as its GL
/// context needs. Jobs run one at a time, in order; the destructor waits for them.
class FrameThread {
 public:
  explicit FrameThread(const engine::render::RenderConfig& config) {
    thread_.Run([&] { renderer_ = std::make_unique<engine::render::Renderer>(config); }).get();
  }
  ~FrameThread() { thread_.Run([this] { renderer_.reset(); }).wait(); }
  FrameThread(const FrameThread&) = delete;
  FrameThread& operator=(const FrameThread&) = delete;
  std::future<void> Run(std::function<void()> job) { return thread_.Run(std::move(job)); }
  /// From a job only.
  engine::render::Renderer& renderer() { return *renderer_; }

 private:
  JobThread thread_;
  std::unique_ptr<engine::render::Renderer> renderer_;
};

/// One world step's work (its length is StateWork::world_steps = 1), kept aside until
/// the controller state it belongs to is known.
struct StepCount {
  StateWork work;
};

/// The removed liquid as the phantom mount's load cell weighs it: its mean reading over
/// a window that closes a lead before the sink first draws a particle, less its mean over
/// the trial's last window, over g. 0.2 s spans 15 periods of the clamp's mode (74 Hz,
/// Bowl) and one of the pool's slosh (~5 Hz), so neither rings into the means. The lead:
/// the sink pulls the liquid toward its mouth before it removes any, and in the last 0.1 s
/// before the first particle the Bowl's pool weighed 44 uN (3 %o) light; 0.2-0.4 s before,
/// within 1 uN of its seeded weight.
class LoadCellScale {
 public:
  LoadCellScale(double dt_s, double g_m_per_s2)
      : window_(Steps(kWindowS, dt_s)), lead_(Steps(kLeadS, dt_s)), g_(g_m_per_s2) {}
  /// After each world step: its reading, and whether the sink has drawn anything yet.
  void Add(double reading_N, bool removed_any) {
    if (removed_any && !before_ && !last_.empty()) before_ = Mean(0, std::min(window_, last_.size()));
    last_.push_back(reading_N);
    if (last_.size() > window_ + lead_) last_.pop_front();
  }
  /// g; 0 if the sink never drew.
  double RemovedGrams() const {
    const std::size_t n = std::min(window_, last_.size());
    return before_ ? (*before_ - Mean(last_.size() - n, last_.size())) / g_ * 1e3 : 0.0;
  }

 private:
  static constexpr double kWindowS = 0.2, kLeadS = 0.2;
  static std::size_t Steps(double s, double dt_s) {
    return std::max<std::size_t>(1, std::size_t(std::lround(s / dt_s)));
  }
  double Mean(std::size_t i0, std::size_t i1) const {  // of last_[i0, i1)
    double s = 0.0;
    for (std::size_t i = i0; i < i1; ++i) s += last_[i];
    return s / double(i1 - i0);
  }
  std::size_t window_, lead_;
  double g_;
  std::deque<double> last_;  // the last window_ + lead_ readings
  std::optional<double> before_;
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

/// One closed-loop run; `on_frame` sees every rendered frame (for datasets).
struct LoopHooks {
  bool labels = false;
  std::function<void(const engine::render::RenderOutput&, const engine::World&)> on_frame;
};

TrialRecord RunLoop(const TrialConfig& cfg, const TrialSpec& spec, const ProgressFn& progress,
                    const LoopHooks& hooks) {
  TrialRecord rec;
  rec.spec = spec;
  const scenes::ScenarioSpec scenario = JitteredScenario(cfg, spec);
  TrialConfig config = cfg;
  config.world.render.sensor.seed = spec.seed;
  engine::World world(config.world, scenario, spec.placement);

  fs::create_directories(config.table_cache_dir);
  std::ostringstream key;
  key << std::hex << robot::LookupTable::Key(world.nominal_model(), config.table);
  auto table = std::make_shared<const robot::LookupTable>(robot::LookupTable::LoadOrBuild(
      world.nominal_model(), config.table,
      (fs::path(config.table_cache_dir) / ("table-" + key.str() + ".bin")).string()));
  controller::Controller ctrl(config.controller, Calibration(world), world.nominal_model(), table);
  // Only with a fault on: a plan without faults runs the loop exactly as before.
  std::optional<FaultInjector> faults;
  if (config.faults.Any()) faults.emplace(config.faults, spec.seed);

  const double frame_period = 1.0 / config.world.camera_rate_hz;
  double next_frame_t = 0.0, next_progress_t = 0.0;
  // Commands in flight: each reaches the actuators controller_latency_s after its frame.
  std::deque<std::pair<double, robot::Joints>> in_flight;
  std::string state = controller::ToString(ctrl.state());
  std::vector<std::pair<double, std::string>> state_changes{{0.0, state}};
  double controller_wall_s = 0.0;
  int controller_steps = 0;
  TrialWarnings warnings;
  LoadCellScale load_cell(world.dt_s(), GravityMagnitude(world));
  std::uint64_t frame_no = 0;
  double max_force_N = 0.0;
  rec.status = "timeout";
  rec.reason = "sim-time cap of " + std::to_string(config.sim_time_cap_s) + " s reached";

  // The frame being rendered and decided on the frame thread while the world steps on.
  // Its command is due only controller_latency_s later, and a decision outside Homing
  // cannot finish the trial (controller::MayFinish), so the record is the same as when
  // every frame is decided before the next world step: the steps meanwhile are kept
  // aside and counted to the state the decision enters.
  struct PendingFrame {
    double t_s = 0.0;
    TimelineSample sample;
    controller::Decision decision;
    std::future<void> done;
    std::vector<StepCount> steps;
  };
  std::optional<PendingFrame> pending;
  // After everything its jobs touch: unwinding waits here for the job in flight.
  FrameThread frames(config.world.render);
  auto count_step = [&](const StepCount& c) { rec.state_work[state] += c.work; };
  // Simulated time is counted in world steps (world.time_s() sums dt, 15.135999999998777 s
  // for 3,784 steps of 4 ms); the record's times are steps x dt.
  std::int64_t world_steps = 0;
  const double dt_s = world.dt_s();
  // Takes the pending frame's decision into the loop; true once the suction finished.
  auto complete_frame = [&] {
    if (!pending) return false;
    pending->done.get();  // rethrows the renderer's failure
    const controller::Decision& d = pending->decision;
    ++controller_steps;
    in_flight.emplace_back(pending->t_s + config.controller_latency_s, d.q_target);
    const std::string new_state = controller::ToString(d.state);
    if (new_state != state) {
      state = new_state;
      state_changes.emplace_back(pending->t_s, state);
    }
    pending->sample.state = state;
    pending->sample.decision = d.reason;
    pending->sample.liquid_px = d.detections.liquid_px;
    pending->sample.liquid_px_around_tip = d.detections.liquid_px_around_tip;
    rec.timeline.push_back(pending->sample);
    for (const StepCount& c : pending->steps) count_step(c);
    pending.reset();
    if (!ctrl.finished()) return false;
    rec.status = "finished";
    rec.reason = rec.timeline.back().decision;
    return true;
  };

  while (world.time_s() < config.sim_time_cap_s) {
    const double t = world.time_s();
    if (t + 1e-9 >= next_frame_t) {
      if (complete_frame()) break;
      next_frame_t += frame_period;
      engine::render::RenderScene scene = world.MakeRenderScene();
      scene.noise_stream = frame_no++;
      pending.emplace();
      pending->t_s = t;
      TimelineSample& s = pending->sample;
      s.step = world_steps;
      s.t_s = StepsToSeconds(world_steps, dt_s);
      s.removed_fraction = world.liquid().removed_fraction();
      const Eigen::Vector3d tip = world.p_W_tip();
      for (int i = 0; i < 3; ++i) s.p_W_tip_m[i] = tip[i];
      s.min_clearance_m = world.ClearanceM();
      s.contact_force_N = 0.0;
      for (const engine::TubeContact& c : world.last_step().contacts) s.contact_force_N += c.f_W.norm();
      // A dataset's hook reads the world at the frame's time: no stepping on meanwhile.
      const bool overlap = !hooks.on_frame && !ctrl.may_finish_next_step();
      pending->done = frames.Run([&, scene = std::move(scene), t, q = world.joints(),
                                  K = world.camera().intrinsics,
                                  X_W_camera = world.camera().X_W_camera,
                                  tip_px = faults ? TipPixel(world) : std::nullopt] {
        engine::render::RenderRequest req;
        req.labels = hooks.labels;
        engine::render::RenderOutput out = frames.renderer().Render(scene, K, X_W_camera, req);
        if (hooks.on_frame) hooks.on_frame(out, world);
        controller::Frame frame = ToFrame(std::move(out), t);
        if (faults) {
          FaultDelivery d = faults->Tick(std::move(frame), tip_px, q);
          const auto w0 = Clock::now();
          pending->decision = ctrl.Step(d.frame ? &*d.frame : nullptr, d.q_measured);
          controller_wall_s += std::chrono::duration<double>(Clock::now() - w0).count();
          return;
        }
        const auto w0 = Clock::now();
        pending->decision = ctrl.Step(&frame, q);
        controller_wall_s += std::chrono::duration<double>(Clock::now() - w0).count();
      });
      if (!overlap && complete_frame()) break;
    }
    if (pending && t + 1e-9 >= pending->t_s + config.controller_latency_s)
      if (complete_frame()) break;
    while (!in_flight.empty() && t + 1e-9 >= in_flight.front().first) {
      world.SetJointTargets(in_flight.front().second);
      in_flight.pop_front();
    }
    const auto s0 = Clock::now();
    const engine::WorldStepInfo& info = world.Step();
    ++world_steps;
    warnings.fluid_unconverged_solves += info.fluid.max_solver_iterations_hit;
    const StepCount c{{.fluid_substeps = info.fluid.substeps,
                       .fluid_particle_substeps = info.fluid.particle_substeps,
                       .solver_iterations = info.fluid.solver_iterations,
                       .fluid_asleep_s = info.fluid.asleep ? world.dt_s() : 0.0,
                       .world_step_wall_s = std::chrono::duration<double>(Clock::now() - s0).count(),
                       .world_steps = 1}};
    const engine::LiquidAccount account = world.liquid();
    load_cell.Add(world.load_cell_N(), account.removed_particles + account.film_removed_parcels > 0);
    if (pending)
      pending->steps.push_back(c);
    else
      count_step(c);
    if (info.collision.in_contact)
      rec.max_penetration_m = std::max(rec.max_penetration_m, info.collision.deepest.penetration_m);
    max_force_N = std::max(max_force_N, engine::MaxForceN(info.contacts));
    if (info.fluid.status != fluid::FluidStatus::kOk) {
      complete_frame();  // cannot finish: the decision was overlapped
      rec.status = "failed";
      rec.reason = std::string("fluid ") + fluid::ToString(info.fluid.status) + ": " + info.fluid.message;
      break;
    }
    if (progress && world.time_s() >= next_progress_t) {
      next_progress_t += config.progress_interval_s;
      progress({world.time_s(), state, world.liquid().removed_fraction()});
    }
  }
  complete_frame();  // the cap came while a frame was decided (never a finishing one)

  world.FinishContacts();
  auto state_at = [&](double t) {
    std::string s = state_changes.front().second;
    for (const auto& [ts, name] : state_changes)
      if (ts <= t) s = name;
    return s;
  };
  for (const auto& e : world.contact_log().events()) {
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
    rec.collisions.push_back(c);
  }
  const engine::LiquidAccount end = world.liquid();
  rec.liquid_particles = int(end.initial_particles);  // with what a bleeding point added
  rec.liquid_mL = end.initial_mL();
  rec.removed_percent = 100.0 * end.removed_fraction();
  if (world.config().film.enabled) rec.film_mL = end.film_mL();
  rec.spilled_mL = end.spilled_mL();
  rec.load_cell_removed_g = load_cell.RemovedGrams();
  rec.sink_removed_g = SinkRemovedGrams(world);
  rec.world_steps = world_steps;
  rec.world_dt_s = dt_s;
  rec.execution_time_s = StepsToSeconds(world_steps, dt_s);
  for (const auto& [name, work] : rec.state_work)
    rec.state_durations_s[name] = StepsToSeconds(work.world_steps.value_or(0), dt_s);
  rec.actions = ctrl.memory().actions;
  rec.homing_count = ctrl.memory().homing_count;
  rec.ik_table_fallbacks = ctrl.status().ik_table_fallbacks;
  rec.max_contact_force_N = max_force_N;
  rec.actuator_stalls = world.actuator_stalls();
  warnings.world_fk_failures = world.fk_failures();
  warnings.controller_fk_failures = ctrl.status().fk_failures;
  warnings.ik_failures = ctrl.status().ik_failures;
  rec.warnings = warnings;
  if (faults) {
    const FaultCounts& f = faults->counts();
    rec.faults = {{"dropped_frames", f.dropped_frames},
                  {"late_frames", f.late_frames},
                  {"depth_hole_frames", f.depth_hole_frames},
                  {"tip_hole_frames", f.tip_hole_frames},
                  {"noisy_frames", f.noisy_frames},
                  {"frozen_joint_frames", f.frozen_joint_frames}};
  }
  rec.controller_rate_hz = controller_wall_s > 0 ? controller_steps / controller_wall_s : 0.0;
  if (progress) progress({world.time_s(), state, end.removed_fraction()});
  return rec;
}

}  // namespace

TrialRecord RunTrial(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress) {
  LoopHooks hooks;
  std::unique_ptr<engine::render::DatasetWriter> writer;
  if (config.save_frames && !config.frames_dir.empty()) {
    writer = std::make_unique<engine::render::DatasetWriter>(config.frames_dir);
    hooks.labels = true;
    hooks.on_frame = [&](const engine::render::RenderOutput& out, const engine::World& w) {
      writer->Add(out, FrameInfo(w));
    };
  }
  TrialRecord rec = RunLoop(config, spec, progress, hooks);
  if (writer) {
    writer->Flush();
    // The PNGs are the record and the video a convenience: a missing ffmpeg or
    // a failed encode is noted in the reason, never a lost trial.
    try {
      if (!writer->WriteVideo(config.world.camera_rate_hz))
        rec.reason += "; no video (ffmpeg not on PATH or no frame), frames kept as PNGs";
    } catch (const std::exception& e) {
      rec.reason += std::string("; video failed: ") + e.what();
    }
  }
  return rec;
}

DatasetResult WriteDataset(const TrialConfig& config, const TrialSpec& spec,
                           const DatasetRequest& request, const ProgressFn& progress) {
  DatasetResult result;
  engine::render::DatasetWriter writer(request.out_dir);
  const double period = request.frame_rate_hz > 0 ? 1.0 / request.frame_rate_hz : 0.0;
  double next_t = 0.0;
  LoopHooks hooks;
  hooks.labels = true;
  hooks.on_frame = [&](const engine::render::RenderOutput& out, const engine::World& w) {
    if (w.time_s() + 1e-9 < next_t) return;
    next_t += period;
    writer.Add(out, FrameInfo(w));
  };
  const TrialRecord rec = RunLoop(config, spec, progress, hooks);
  writer.Flush();
  result.status = rec.status == "failed" ? "failed" : "finished";
  result.reason = rec.reason;
  result.frames = writer.frame_count();
  return result;
}

}  // namespace ctcr::experiments
