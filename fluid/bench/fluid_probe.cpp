// Stability and cost probe for the fluid solver (not a test): runs one bench scene
// for a number of 4 ms world steps with a chosen dt_max / CFL and prints, per step
// block, density errors, sub-steps, iterations and speed, then CPU time per thread.
// Used to choose the default dt_max (fluid/README.md, "Benchmark").
//   ./build-fluid/fluid/fluid_probe --scene bowl --dt_max_ms 2 --steps 250
// Scenes: box05 (3 cm box, 1.41 mL, 0.5 mm), box025 (same, 0.25 mm), bowl (r 1.3 cm,
// 1.5 mL, 0.5 mm), slosh (the bowl tilted and shaken: a moving-boundary case), column
// (8 x 8 mm box filled 6.7 mm deep: the Bowl's hydrostatic head on flat walls),
// tube (the bowl with bench_fluid's dipped tube), suction (the same with the trial's sink
// at the tube's tip).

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

int main(int argc, char** argv) {
  std::string scene = "bowl";
  double dt_max_ms = 0.5, cfl = 0.4, world_ms = 4.0;
  int steps = 100, threads = 2, every = 25, settle = 0;
  double clearance = -1.0;
  int min_iters = -1;
  double wall_factor = -1.0;
  double slope_fit = -1;
  double density_tol = -1, divergence_tol = -1;
  int sink_fade = -1;
  double sigma = -1, adhesion = -1;  // surface tension (N/m) on where >= 0
  double wall_friction = -1;          // 1 = no-slip walls (the default is free slip, 0)
  double wall_barrier = -1;           // FluidParams::wall_barrier where >= 0
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--scene") scene = v;
    else if (k == "--dt_max_ms") dt_max_ms = std::atof(v.c_str());
    else if (k == "--cfl") cfl = std::atof(v.c_str());
    else if (k == "--world_ms") world_ms = std::atof(v.c_str());
    else if (k == "--steps") steps = std::atoi(v.c_str());
    else if (k == "--threads") threads = std::atoi(v.c_str());
    else if (k == "--every") every = std::atoi(v.c_str());
    else if (k == "--settle_steps") settle = std::atoi(v.c_str());
    else if (k == "--clearance") clearance = std::atof(v.c_str());
    else if (k == "--min_iters") min_iters = std::atoi(v.c_str());
    else if (k == "--wall_factor") wall_factor = std::atof(v.c_str());
    else if (k == "--slope_fit") slope_fit = std::atof(v.c_str());
    else if (k == "--density_tol") density_tol = std::atof(v.c_str());
    else if (k == "--divergence_tol") divergence_tol = std::atof(v.c_str());
    else if (k == "--sink_fade_substeps") sink_fade = std::atoi(v.c_str());
    else if (k == "--surface_tension_n_per_m") sigma = std::atof(v.c_str());
    else if (k == "--adhesion") adhesion = std::atof(v.c_str());
    else if (k == "--wall_friction") wall_friction = std::atof(v.c_str());
    else if (k == "--wall_barrier") wall_barrier = std::atof(v.c_str());
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  FluidParams p = BloodParams();
  p.thread_count = threads;
  p.cfl_number = cfl;
  p.dt_max_s = dt_max_ms * 1e-3;
  if (clearance >= 0.0) p.wall_clearance_factor = clearance;
  if (min_iters >= 1) p.min_solver_iterations = min_iters;
  if (wall_factor >= 0.0) p.wall_pressure_factor = wall_factor;
  if (slope_fit >= 0) p.wall_slope_ratio = slope_fit;
  if (density_tol > 0) p.density_tolerance = density_tol;
  if (divergence_tol > 0) p.divergence_tolerance = divergence_tol;
  if (sink_fade >= 1) p.sink_fade_substeps = sink_fade;
  if (sigma >= 0) {
    p.surface_tension_enabled = true;
    p.surface_tension_n_per_m = sigma;
  }
  if (adhesion >= 0) p.adhesion = adhesion;
  if (wall_friction >= 0) p.wall_friction = wall_friction;
  if (wall_barrier >= 0) p.wall_barrier = wall_barrier;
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
  int64_t subs = 0, iters = 0, proj = 0;  // proj: wall projections (StepResult)
  double blk_max = 0, blk_mean = 0, blk_v = 0;
  int blk_iters = 0, blk_subs = 0;
  int64_t blk_proj = 0;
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
    subs += r.substeps;
    iters += r.solver_iterations;
    proj += r.wall_projections;
    blk_proj += r.wall_projections;
    dt_sum += r.mean_dt_s * r.substeps;
    blk_max = std::max(blk_max, r.max_density_error);
    blk_mean = std::max(blk_mean, r.mean_density_error);
    blk_v = std::max(blk_v, r.max_speed_m_per_s);
    blk_iters += r.solver_iterations;
    blk_subs += r.substeps;
    if (k >= 25) worst = std::max(worst, r.max_density_error);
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
          "t %.3f s  max_err %.4f  mean_err %.5f  vmax %.3f m/s  subs %d  iters/sub %.1f  "
          "projected/sub %.1f  "
          "densest at (%.2f %.2f %.2f) mm  fastest %.3f m/s at (%.2f %.2f %.2f) mm "
          "v (%.3f %.3f %.3f)\n",
          (k + 1) * in.dt_s, blk_max, blk_mean, blk_v, blk_subs, double(blk_iters) / blk_subs,
          double(blk_proj) / blk_subs,
          1e3 * sc.state.x[im], 1e3 * sc.state.y[im], 1e3 * sc.state.z[im],
          std::sqrt(speed2(iv)), 1e3 * sc.state.x[iv], 1e3 * sc.state.y[iv],
          1e3 * sc.state.z[iv], sc.state.vx[iv], sc.state.vy[iv], sc.state.vz[iv]);
      blk_max = blk_mean = blk_v = 0;
      blk_iters = blk_subs = 0;
      blk_proj = 0;
    }
  }
  std::printf("state digest %016llx (%lld particles)\n", static_cast<unsigned long long>(StateDigest(sc.state)),
              static_cast<long long>(sc.state.size()));
  double load[3];
  LoadAverage(load);
  const double sim = steps * in.dt_s;
  std::printf(
      "RESULT scene %s dt_max %.2f ms: mean dt %.3f ms, iters/sub %.2f, projected/sub %.1f, "
      "worst max_err after 0.1 s %.4f\n  us/particle-step: main-thread CPU %.3f, process CPU %.3f (sum of threads), "
      "wall %.3f\n  s per sim s: main-thread CPU %.2f, process CPU %.2f, wall %.2f  "
      "(load average %.2f %.2f %.2f)\n",
      scene.c_str(), dt_max_ms, 1e3 * dt_sum / double(subs), double(iters) / double(subs),
      double(proj) / double(subs), worst,
      1e6 * clock.cpu_main_s / psteps, 1e6 * clock.cpu_all_s / psteps,
      1e6 * clock.wall_s / psteps, clock.cpu_main_s / sim, clock.cpu_all_s / sim,
      clock.wall_s / sim, load[0], load[1], load[2]);
  return 0;
}
