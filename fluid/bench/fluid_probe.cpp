// Stability and cost probe for the fluid solver (not a test): runs one bench scene
// for a number of 4 ms world steps with a chosen dt_max / CFL and prints, per step
// block, density errors, sub-steps, iterations and speed, then CPU time per thread.
// Used to choose the default dt_max (fluid/README.md, "Benchmark").
//   ./build/fluid/fluid_probe --scene bowl --dt_max_ms 1 --steps 250   (--help: every option)
// Scenes: box05 (3 cm box, 1.41 mL, 0.5 mm), box025 (same, 0.25 mm), bowl (r 1.3 cm,
// 1.5 mL, 0.5 mm), slosh (the bowl tilted and shaken: a moving-boundary case), column
// (8 x 8 mm box filled 6.7 mm deep: the Bowl's hydrostatic head on flat walls),
// tube (the bowl with bench_fluid's dipped tube), suction (the same with the trial's sink
// at the tube's tip).

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include "fluid/bench/bench_scenes.h"
#include "fluid/state_digest.h"

namespace {
using namespace ctcr::fluid;
using namespace ctcr::fluid::bench;

Scene MakeScene(const std::string& name, FluidParams p) {
  if (name == "box05" || name == "box025") {
    p.particle_spacing_m = name == "box05" ? 5e-4 : 2.5e-4;
    return MakeBox(p);
  }
  p.particle_spacing_m = 5e-4;
  if (name == "column")  // 8 x 8 x 12 mm, filled 6.7 mm deep: the Bowl's head on flat walls
    return MakeBox(p, Eigen::Vector3d(8e-3, 8e-3, 12e-3), 8e-3 * 8e-3 * 6.7e-3);
  return MakeBowl(p);
}

}  // namespace

// Over 120 lines, on purpose: a probe that reads top to bottom, its options one per line
// with their ranges (half the body), then the settle, the measured steps and one printed
// line per block; split, its options would sit apart from the loop that reads them.
int main(int argc, char** argv) try {
  CLI::App app{"Fluid stability and cost probe: one bench scene, per-block errors and speed"};
  app.option_defaults()->always_capture_default();
  std::string scene = "bowl";
  double dt_max_ms = 0.5, cfl = 0.4, world_ms = 4.0;
  int steps = 100, threads = 2, every = 25, settle = 0;
  app.add_option("--scene", scene, "Bench scene")
      ->check(CLI::IsMember({"box05", "box025", "bowl", "slosh", "column", "tube", "suction"}))
      ;
  app.add_option("--dt_max_ms", dt_max_ms, "Sub-step cap (ms)")->check(CLI::PositiveNumber);
  app.add_option("--cfl", cfl, "CFL number")->check(CLI::PositiveNumber);
  app.add_option("--world_ms", world_ms, "World step (ms)")->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "World steps measured")->check(CLI::Range(1, 10000000));
  app.add_option("--threads", threads, "Fluid threads")->check(CLI::Range(1, 256));
  app.add_option("--every", every, "World steps per printed block")->check(CLI::Range(1, 10000000));
  app.add_option("--settle_steps", settle, "World steps at a 0.5 ms cap before measuring")
      ->check(CLI::Range(0, 10000000));
  // FluidParams overrides: each applies only where given (its range is FluidParams').
  FluidParams p = BloodParams();
  app.add_option("--clearance", p.wall_clearance_factor, "FluidParams::wall_clearance_factor")->check(CLI::NonNegativeNumber);
  app.add_option("--min_iters", p.min_solver_iterations, "FluidParams::min_solver_iterations")->check(CLI::Range(1, 100));
  app.add_option("--wall_factor", p.wall_pressure_factor, "FluidParams::wall_pressure_factor")->check(CLI::NonNegativeNumber);
  app.add_option("--slope_fit", p.wall_slope_ratio, "FluidParams::wall_slope_ratio")->check(CLI::NonNegativeNumber);
  app.add_option("--density_tol", p.density_tolerance, "FluidParams::density_tolerance")->check(CLI::PositiveNumber);
  app.add_option("--divergence_tol", p.divergence_tolerance, "FluidParams::divergence_tolerance")->check(CLI::PositiveNumber);
  app.add_option("--sink_fade_substeps", p.sink_fade_substeps, "FluidParams::sink_fade_substeps")->check(CLI::Range(1, 1000));
  CLI::Option* sigma = app.add_option("--surface_tension_n_per_m", p.surface_tension_n_per_m,
                                      "Surface tension (N/m); given, it turns surface tension on")
                           ->check(CLI::NonNegativeNumber);
  app.add_option("--adhesion", p.adhesion, "FluidParams::adhesion")->check(CLI::NonNegativeNumber);
  app.add_option("--wall_friction", p.wall_friction, "FluidParams::wall_friction (1 = no slip)")->check(CLI::NonNegativeNumber);
  app.add_option("--wall_barrier", p.wall_barrier, "FluidParams::wall_barrier")->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  if (sigma->count() > 0) p.surface_tension_enabled = true;
  p.thread_count = threads;
  p.cfl_number = cfl;
  p.dt_max_s = dt_max_ms * 1e-3;
  Scene sc = MakeScene(scene, p);
  RelaxSeededState(*sc.model, sc.state, 10);
  const bool slosh = scene == "slosh";
  StepInputs in;
  in.dt_s = world_ms * 1e-3;
  if (scene == "tube" || scene == "suction") in.capsules = DippedTube();
  if (settle > 0) {  // settle at a 0.5 ms cap first, then go on with the chosen cap
    FluidParams q = p;
    q.dt_max_s = 5e-4;
    Scene small = MakeScene(scene, q);
    small.state = sc.state;
    for (int k = 0; k < settle; ++k) Step(*small.model, small.state, in);
    sc.state = small.state;
  }
  if (scene == "suction") in.sinks = {DippedTubeSink()};  // opens on the settled pool
  std::printf("scene %s particles %lld dt_max %.2f ms cfl %.2f threads %d\n", scene.c_str(),
              static_cast<long long>(sc.state.size()), dt_max_ms, cfl, threads);
  StepClock clock;
  double psteps = 0, dt_sum = 0, worst = 0;
  // Sub-steps, solver iterations (all, and the divergence solves'), wall projections:
  // summed over the run and over the printed block.
  struct Counts {
    int64_t subs = 0, iters = 0, div_iters = 0, proj = 0;
    void Add(const StepResult& r) {
      subs += r.substeps;
      iters += r.solver_iterations;
      div_iters += r.divergence_iterations;
      proj += r.wall_projections;
    }
    double PerSub(int64_t n) const { return double(n) / double(subs); }
  } all, blk;
  double blk_max = 0, blk_mean = 0, blk_v = 0;
  for (int k = 0; k < steps; ++k) {
    if (slosh) {  // rock the bowl +-10 degrees about x at 2 Hz
      const double t = (k + 1) * in.dt_s, a = 0.1745 * std::sin(2 * std::numbers::pi * 2.0 * t);
      BoundaryPose pose;
      pose.X_W_body = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX());
      pose.w_W = Eigen::Vector3d(0.1745 * 2 * std::numbers::pi * 2.0 * std::cos(2 * std::numbers::pi * 2.0 * t), 0, 0);
      in.bodies = {pose};
    }
    const StepResult r = clock.Timed(*sc.model, sc.state, in);
    if (r.status != FluidStatus::kOk) {
      std::printf("step %d status %s: %s\n", k, ToString(r.status), r.message.c_str());
      return 1;
    }
    psteps += double(r.particle_substeps);
    all.Add(r);
    blk.Add(r);
    dt_sum += r.mean_dt_s * r.substeps;
    blk_max = std::max(blk_max, r.max_density_error);
    blk_mean = std::max(blk_mean, r.mean_density_error);
    blk_v = std::max(blk_v, r.max_speed_m_per_s);
    if ((k + 1) * in.dt_s > 0.1 + 1e-9) worst = std::max(worst, r.max_density_error);  // after 0.1 s, any world step
    if ((k + 1) % every == 0) {
      // The particle with the largest key(i), first on ties.
      auto argmax = [&](auto key) {
        int64_t best = 0;
        for (int64_t i = 1; i < int64_t(sc.state.size()); ++i)
          if (key(i) > key(best)) best = i;
        return best;
      };
      auto speed2 = [&](int64_t i) {
        return sc.state.vx[i] * sc.state.vx[i] + sc.state.vy[i] * sc.state.vy[i] +
               sc.state.vz[i] * sc.state.vz[i];
      };
      // Where the densest particle sits (density is from the last sub-step's start),
      // and the fastest: a blow-up starts at one place (wall, surface, corner).
      const int64_t im = argmax([&](int64_t i) { return sc.state.density_kg_per_m3[i]; });
      const int64_t iv = argmax(speed2);
      std::printf(
          "t %.3f s  max_err %.4f  mean_err %.5f  vmax %.3f m/s  subs %d  iters/sub %.1f (divergence %.2f)  "
          "projected/sub %.1f  "
          "densest at (%.2f %.2f %.2f) mm  fastest %.3f m/s at (%.2f %.2f %.2f) mm "
          "v (%.3f %.3f %.3f)\n",
          (k + 1) * in.dt_s, blk_max, blk_mean, blk_v, int(blk.subs), blk.PerSub(blk.iters),
          blk.PerSub(blk.div_iters), blk.PerSub(blk.proj),
          1e3 * sc.state.x[im], 1e3 * sc.state.y[im], 1e3 * sc.state.z[im],
          std::sqrt(speed2(iv)), 1e3 * sc.state.x[iv], 1e3 * sc.state.y[iv],
          1e3 * sc.state.z[iv], sc.state.vx[iv], sc.state.vy[iv], sc.state.vz[iv]);
      blk_max = blk_mean = blk_v = 0;
      blk = Counts{};
    }
  }
  std::printf("state digest %016llx (%lld particles)\n", static_cast<unsigned long long>(StateDigest(sc.state)),
              static_cast<long long>(sc.state.size()));
  double load[3];
  LoadAverage(load);
  const double sim = steps * in.dt_s;
  std::printf(
      "RESULT scene %s dt_max %.2f ms: mean dt %.3f ms, iters/sub %.2f (divergence %.2f), projected/sub %.1f, "
      "worst max_err after 0.1 s %.4f\n  us/particle-step: main-thread CPU %.3f, process CPU %.3f (sum of threads), "
      "wall %.3f\n  s per sim s: main-thread CPU %.2f, process CPU %.2f, wall %.2f  "
      "(load average %.2f %.2f %.2f)\n",
      scene.c_str(), dt_max_ms, 1e3 * dt_sum / double(all.subs), all.PerSub(all.iters),
      all.PerSub(all.div_iters), all.PerSub(all.proj), worst,
      1e6 * clock.cpu_main_s / psteps, 1e6 * clock.cpu_all_s / psteps,
      1e6 * clock.wall_s / psteps, clock.cpu_main_s / sim, clock.cpu_all_s / sim,
      clock.wall_s / sim, load[0], load[1], load[2]);
  return 0;
} catch (const std::exception& e) {  // a FluidParams out of its range names its key
  std::fprintf(stderr, "fluid_probe: %s\n", e.what());
  return 2;
}
