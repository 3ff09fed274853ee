// Fluid benchmark: 3 cm box holding 1.41 mL at 0.5 and 0.25 mm spacing, and a
// hemispherical bowl (radius 1.3 cm) holding 1.5 mL at 0.5 mm, blood, 2 threads;
// the bowl again with a tube of 50 capsules dipped 2.6 mm into the liquid, as in a
// trial's suction, once with the sink left out (the particle count stays fixed) and
// once with the trial's sink drawing at its tip (0.41 mL/s: the suction phase's
// solver work; 25 steps remove ~0.04 mL of the 1.5), and once more with a 50 um wall
// film above the pool (film_ms_per_step: its step's wall time; film_share: of the whole).
// Each benchmark iteration is one engine step of 4 ms (sub-stepped inside).
// Counters: us_per_particle_step (wall time / particles / fluid sub-steps),
// cpu_main_us_per_particle_step (the calling thread's CPU time, CLOCK_THREAD_CPUTIME_ID),
// cpu_all_us_per_particle_step (process CPU, all threads, getrusage), mean_dt_ms,
// wall_s_per_sim_s, cpu_main_s_per_sim_s, particles, iters_per_substep, load_avg_1min.
// On a shared machine the wall figures follow the load; CPU per thread does less.
//   ./build/fluid/bench_fluid   (iterations fixed per case)

#include <benchmark/benchmark.h>


#include <algorithm>
#include <chrono>

#include "fluid/bench/bench_scenes.h"
#include "fluid/wall_film.h"

namespace {
using namespace ctcr::fluid;
using namespace ctcr::fluid::bench;

Scene MakeBox(double spacing, int threads) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = spacing;
  p.thread_count = threads;
  return bench::MakeBox(p);
}

Scene MakeBowl(double spacing, int threads, int sink_fade_substeps = FluidParams{}.sink_fade_substeps) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = spacing;
  p.thread_count = threads;
  p.sink_fade_substeps = sink_fade_substeps;
  return bench::MakeBowl(p);
}

// A wall film over the bowl's wall above the pool (Run steps it after each fluid step).
struct Film {
  std::unique_ptr<WallFilmModel> model;
  WallFilmState state;
};

// World steps of 4 ms that settle the relaxed lattice before a case is timed: 0.2 s. A fresh
// pool is not what a trial runs on (a trial's pool settles while the robot homes, then
// sleeps), and its first 0.1-0.2 s cost more: fluid_probe's Bowl ran 9.9 iterations per sub-step
// over 0-0.1 s and 5.2-5.7 in every 0.1 s from 0.1 s to 1 s; the 0.25 mm box 12.6 over its
// first 12 ms after 20 ms (this bench's window until 2026-12-23) and 4.4 over 0.2-0.4 s.
constexpr int kSettleSteps = 50;

void Run(benchmark::State& bs, Scene sc, std::vector<Capsule> capsules = {},
         std::vector<Sink> sinks = {}, double film_thickness_m = 0.0) {
  StepInputs in;
  in.dt_s = 0.004;
  in.capsules = std::move(capsules);
  RelaxSeededState(*sc.model, sc.state, 10);
  for (int i = 0; i < kSettleSteps; ++i) Step(*sc.model, sc.state, in);
  in.sinks = std::move(sinks);  // the sink opens on the settled pool
  Film film;
  FilmStepInputs film_in;
  film_in.capsules = in.capsules;
  film_in.sinks = in.sinks;
  if (film_thickness_m > 0.0) {
    double z_pool = -1.0;
    for (int64_t i = 0; i < sc.state.size(); ++i) z_pool = std::max(z_pool, sc.state.z[i]);
    film.model = std::make_unique<WallFilmModel>(*sc.model, 0, WallFilmParams{});
    const Eigen::Vector3d lo = Eigen::Vector3d::Constant(-0.02), hi(0.02, 0.02, -1e-3);
    SeedFilm(*film.model, *sc.model, film.state, film_thickness_m, lo, hi,
             [&](const Eigen::Vector3d& q) { return q.z() > z_pool + sc.model->params().particle_spacing_m; });
    bs.counters["film_parcels"] = double(film.state.parcels());
  }
  double film_wall_s = 0.0;
  StepClock clock;
  double sim = 0, particle_steps = 0, dt_sum = 0;
  int64_t subs = 0, iters = 0;
  for (auto _ : bs) {
    const StepResult r = clock.Timed(*sc.model, sc.state, in);
    sim += in.dt_s;
    subs += r.substeps;
    iters += r.solver_iterations;
    dt_sum += r.mean_dt_s * r.substeps;
    particle_steps += double(r.particle_substeps);
    if (r.status != FluidStatus::kOk) bs.SkipWithError(r.message.c_str());
    if (film.model) {
      film_in.sink_particles_this_step = r.removed_this_step;
      const auto f0 = std::chrono::steady_clock::now();
      StepFilm(*film.model, *sc.model, film.state, sc.state, film_in);
      film_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
    }
  }
  if (film.model) {
    bs.counters["film_ms_per_step"] = 1e3 * film_wall_s / double(bs.iterations());
    bs.counters["film_share"] = film_wall_s / (film_wall_s + clock.wall_s);
  }
  bs.counters["particles"] = double(sc.state.size());
  bs.counters["us_per_particle_step"] = 1e6 * clock.wall_s / particle_steps;
  bs.counters["cpu_main_us_per_particle_step"] = 1e6 * clock.cpu_main_s / particle_steps;
  bs.counters["cpu_all_us_per_particle_step"] = 1e6 * clock.cpu_all_s / particle_steps;
  bs.counters["cpu_main_s_per_sim_s"] = clock.cpu_main_s / sim;
  double load[3];
  LoadAverage(load);
  bs.counters["load_avg_1min"] = load[0];
  bs.counters["mean_dt_ms"] = 1e3 * dt_sum / double(subs);
  bs.counters["wall_s_per_sim_s"] = clock.wall_s / sim;
  bs.counters["iters_per_substep"] = double(iters) / double(subs);
}

// A trial's start-up: the bowl's FluidModel (its baked distance and volume grids,
// 2 threads) and the seeded lattice.
void BM_Bake_Bowl_0p5mm(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(MakeBowl(5e-4, 2).model.get());
}

void BM_Box_0p5mm(benchmark::State& s) { Run(s, MakeBox(5e-4, 2)); }
void BM_Box_0p25mm(benchmark::State& s) { Run(s, MakeBox(2.5e-4, 2)); }
void BM_Bowl_0p5mm(benchmark::State& s) { Run(s, MakeBowl(5e-4, 2)); }
void BM_Bowl_0p5mm_Tube(benchmark::State& s) { Run(s, MakeBowl(5e-4, 2), DippedTube()); }
void BM_Bowl_0p5mm_Suction(benchmark::State& s) {
  Run(s, MakeBowl(5e-4, 2), DippedTube(), {DippedTubeSink()});
}
// The same with each capture removed whole, at once (FluidParams::sink_fade_substeps 1).
void BM_Bowl_0p5mm_SuctionWhole(benchmark::State& s) {
  Run(s, MakeBowl(5e-4, 2, 1), DippedTube(), {DippedTubeSink()});
}
// The bowl with the dipped tube and its sink, and a 50 um wall film above the pool.
void BM_Bowl_0p5mm_SuctionFilm(benchmark::State& s) {
  Run(s, MakeBowl(5e-4, 2), DippedTube(), {DippedTubeSink()}, 5e-5);
}
BENCHMARK(BM_Box_0p5mm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
BENCHMARK(BM_Bowl_0p5mm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
BENCHMARK(BM_Bowl_0p5mm_Tube)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
BENCHMARK(BM_Bowl_0p5mm_Suction)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
BENCHMARK(BM_Bowl_0p5mm_SuctionWhole)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
BENCHMARK(BM_Bowl_0p5mm_SuctionFilm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
BENCHMARK(BM_Bake_Bowl_0p5mm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(BM_Box_0p25mm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(25);
}  // namespace

BENCHMARK_MAIN();
