#pragma once
// Scenes and clocks shared by bench_fluid and fluid_probe (benchmarks only).

#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "fluid/fluid.h"
#include "fluid/seeding.h"
#include "fluid/shapes.h"
#include "fluid/sink.h"

namespace ctcr::fluid::bench {

struct Scene {
  std::unique_ptr<FluidModel> model;
  FluidState state;
};

/// Open box with its corner at the origin, inner size size_m, holding volume_m3
/// (p.particle_spacing_m and thread_count as given).
inline Scene MakeBox(const FluidParams& p, const Eigen::Vector3d& size_m, double volume_m3) {
  BoxCavitySdf box{Eigen::Vector3d(0, 0, 0), size_m, true};
  RigidBoundaryDesc d{"box", box, Eigen::Vector3d::Constant(-2e-3),
                      size_m + Eigen::Vector3d::Constant(2e-3), 0.0};
  Scene s;
  s.model = std::make_unique<FluidModel>(p, std::vector<RigidBoundaryDesc>{d});
  SeedRequest r{box, Eigen::Vector3d::Zero(), size_m};
  r.spacing_m = p.particle_spacing_m;
  r.target_volume_m3 = volume_m3;
  s.state = MakeState(*s.model, SeedLattice(r).positions_W);
  return s;
}

/// 3 cm open box holding 1.41 mL.
inline Scene MakeBox(const FluidParams& p) {
  return MakeBox(p, Eigen::Vector3d::Constant(0.03), 1.41e-6);
}

/// Hemispherical bowl (radius 1.3 cm, the Bowl phantom's cavity) holding 1.5 mL.
inline Scene MakeBowl(const FluidParams& p) {
  const double R = 0.013;
  BowlSdf bowl{Eigen::Vector3d(0, 0, 0), R};
  RigidBoundaryDesc d{"bowl", bowl, Eigen::Vector3d(-R - 2e-3, -R - 2e-3, -R - 2e-3),
                      Eigen::Vector3d(R + 2e-3, R + 2e-3, 4e-3), 0.0};
  Scene s;
  s.model = std::make_unique<FluidModel>(p, std::vector<RigidBoundaryDesc>{d});
  SeedRequest r{bowl, Eigen::Vector3d::Constant(-R), Eigen::Vector3d(R, R, 0.0)};
  r.spacing_m = p.particle_spacing_m;
  r.target_volume_m3 = 1.5e-6;
  s.state = MakeState(*s.model, SeedLattice(r).positions_W);
  return s;
}

/// The dipped tube's tip (m, world): 2 mm off the bowl's axis, 9 mm below the rim.
inline const Eigen::Vector3d kDippedTubeTip_W(2e-3, 0.0, -9e-3);

/// 50 capsules of 1 mm, radius 0.5 mm, hanging straight down to kDippedTubeTip_W:
/// 2.6 mm under the 1.5 mL surface.
inline std::vector<Capsule> DippedTube() {
  std::vector<Capsule> tube;
  constexpr double kLen = 1e-3, kRadius = 0.5e-3;
  for (int i = 0; i < 50; ++i) {
    Capsule c;
    c.a_W = kDippedTubeTip_W + Eigen::Vector3d(0, 0, (50 - i) * kLen);
    c.b_W = kDippedTubeTip_W + Eigen::Vector3d(0, 0, (49 - i) * kLen);
    c.radius_m = kRadius;
    tube.push_back(c);
  }
  return tube;
}

/// The trial's sink at the dipped tube's tip: the inner tube's bore (0.8 mm), a 1 mm
/// capture zone and the Poiseuille flow of the default 20 kPa vacuum through its
/// 139 mm (0.413 mL/s, engine/suction.h; the fluid library cannot call the engine).
inline Sink DippedTubeSink() {
  Sink s;
  s.position_W = kDippedTubeTip_W;
  s.axis_W = -Eigen::Vector3d::UnitZ();
  s.mouth_radius_m = 0.4e-3;
  s.capture_radius_m = 1e-3;
  s.flow_cap_m3_per_s = 0.413e-6;
  return s;
}

/// CPU time of the calling thread, s.
inline double ThreadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// CPU time of the process (all threads), s.
inline double ProcessCpuS() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// 1-, 5- and 15-minute load averages (-1 where unreadable).
inline void LoadAverage(double out[3]) {
  out[0] = out[1] = out[2] = -1.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &out[0], &out[1], &out[2]) != 3) out[0] = -1.0;
    std::fclose(f);
  }
}

/// Wall and CPU time summed over timed steps, s.
struct StepClock {
  double wall_s = 0.0;
  double cpu_main_s = 0.0;  ///< calling thread
  double cpu_all_s = 0.0;   ///< all threads

  /// One Step, timed on all three clocks.
  StepResult Timed(const FluidModel& model, FluidState& state, const StepInputs& in) {
    const double c0 = ThreadCpuS(), a0 = ProcessCpuS();
    const auto t0 = std::chrono::steady_clock::now();
    StepResult r = Step(model, state, in);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_main_s += ThreadCpuS() - c0;
    cpu_all_s += ProcessCpuS() - a0;
    return r;
  }
};

}  // namespace ctcr::fluid::bench
