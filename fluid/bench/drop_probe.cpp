// Surface tension probe (not a test): a drop of blood without gravity, free or on a floor,
// with the Akinci 2013 cohesion and curvature forces on (fluid/bench/drop_scene.h).
// Measurements against closed forms (fluid/MEASUREMENTS.md):
//   static:    mean pressure within R/2 of the centre after --seconds; Laplace: 2 sigma / R
//              above the bulk's own cohesive pressure, so compare radii.
//   oscillate: the drop starts in its l = 2 mode; a damped cosine fitted to its quadrupole
//              moment gives the frequency (against Rayleigh's sqrt(8 sigma / (rho R^3)))
//              and the decay rate (against Lamb's 5 nu / R^2).
//   sessile:   the drop rests on a floor (--adhesion); its contact angle as a spherical cap.
//   ./build/fluid/drop_probe --mode oscillate --radius_mm 3 --sigma_n_per_m 0.056
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fluid/bench/drop_scene.h"

namespace {
using namespace ctcr::fluid;
using namespace ctcr::fluid::bench;

struct Options {
  std::string mode = "oscillate";
  double radius_m = 3e-3, sigma = 0.056, spacing_m = 5e-4, seconds = 0.4;
  double viscosity_pa_s = -1.0;  // < 0: blood's
  double amplitude = 0.2;        // the l = 2 mode's quadrupole swing / mean square radius
  double dt_max_s = 1e-3;
  int every = 10;
  bool dump = false;  // print the quadrupole series
  double adhesion = 1.0;  // FluidParams::adhesion (sessile mode; the free drop meets no wall)
};

// The options, or exits: 0 after --help, 2 with the flag and its allowed values.
Options Parse(int argc, char** argv) {
  Options o;
  CLI::App app{"Surface tension probe: a drop of blood without gravity (fluid/MEASUREMENTS.md)"};
  app.option_defaults()->always_capture_default();
  double radius_mm = 1e3 * o.radius_m, spacing_mm = 1e3 * o.spacing_m, dt_max_ms = 1e3 * o.dt_max_s;
  app.add_option("--mode", o.mode, "What to measure")
      ->check(CLI::IsMember({"static", "oscillate", "sessile"}));
  CLI::Option* radius = app.add_option("--radius_mm", radius_mm, "Drop radius (mm)")->check(CLI::PositiveNumber);
  app.add_option("--sigma_n_per_m", o.sigma, "Surface tension (N/m)")->check(CLI::NonNegativeNumber);
  CLI::Option* spacing = app.add_option("--spacing_mm", spacing_mm, "Particle spacing (mm)")->check(CLI::PositiveNumber);
  app.add_option("--seconds", o.seconds, "Simulated time (s)")->check(CLI::PositiveNumber);
  app.add_option("--viscosity_pa_s", o.viscosity_pa_s, "Dynamic viscosity (Pa s); blood's if absent")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--amplitude", o.amplitude, "The l = 2 mode's swing / mean square radius")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--every", o.every, "World steps (1 ms) per printed line")->check(CLI::Range(1, 1000000));
  CLI::Option* dt_max = app.add_option("--dt_max_ms", dt_max_ms, "Sub-step cap (ms)")->check(CLI::PositiveNumber);
  app.add_option("--dump", o.dump, "1: print the quadrupole series")->check(CLI::Range(0, 1));
  app.add_option("--adhesion", o.adhesion, "FluidParams::adhesion (sessile mode)")->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e));
  }
  // Converted only where given: the defaults stay the SI values above, bit for bit.
  if (radius->count() > 0) o.radius_m = 1e-3 * radius_mm;
  if (spacing->count() > 0) o.spacing_m = 1e-3 * spacing_mm;
  if (dt_max->count() > 0) o.dt_max_s = 1e-3 * dt_max_ms;
  return o;
}

// Steps a scene without gravity for o.seconds in 1 ms world steps and calls report(t_s,
// result) every o.every steps. 1 if a step failed.
template <class Report>
int RunAndReport(DropScene& d, const Options& o, Report report) {
  const StepInputs in = DropStepInputs();
  const int steps = int(std::lround(o.seconds / in.dt_s));
  for (int t = 0; t < steps; ++t) {
    const StepResult r = Step(*d.model, d.state, in);
    if (r.status != FluidStatus::kOk) {
      std::printf("stopped: %s\n", r.message.c_str());
      return 1;
    }
    if ((t + 1) % o.every == 0) report((t + 1) * in.dt_s, r);
  }
  return 0;
}

int Static(const FluidParams& p, const Options& o) {
  DropScene d = MakeDropScene(p, o.radius_m);
  const FluidState& s = d.state;
  return RunAndReport(d, o, [&](double t_s, const StepResult& r) {
    const Eigen::Vector3d cm = CentreOfMass(s);
    const double R = RmsRadius(s);
    double p_in = 0.0;
    int n_in = 0;
    for (int64_t i = 0; i < s.size(); ++i)
      if ((s.position(i) - cm).norm() < 0.5 * R) {
        p_in += s.pressure_pa[i];
        ++n_in;
      }
    p_in /= std::max(n_in, 1);
    std::printf("t %.3f s  R %.3f mm  p_in %.2f Pa (2 sigma / R %.2f)  vmax %.4f m/s  iters %d  substeps %d\n",
                t_s, R * 1e3, p_in, 2.0 * o.sigma / R, r.max_speed_m_per_s, r.solver_iterations,
                r.substeps);
  });
}

// A drop on a floor without gravity settles to a spherical cap (MeasureCap).
int Sessile(const FluidParams& p, const Options& o) {
  DropScene d = MakeSessileScene(p, o.radius_m);
  return RunAndReport(d, o, [&](double t_s, const StepResult& r) {
    const Cap cap = MeasureCap(d.state, p.particle_spacing_m);
    std::printf("t %.3f s  height %.3f mm  base radius %.3f mm  contact angle %.1f deg (volume, height), %.1f deg (base, height)  vmax %.4f m/s\n",
                t_s, cap.height_m * 1e3, cap.base_radius_m * 1e3,
                cap.theta_volume_rad * 180.0 / std::numbers::pi, cap.theta_base_rad * 180.0 / std::numbers::pi,
                r.max_speed_m_per_s);
  });
}

int Oscillate(const FluidParams& p, const Options& o) {
  const Oscillation osc = MeasureQuadrupoleOscillation(p, o.radius_m, o.amplitude, o.seconds);
  if (o.dump)
    for (size_t i = 0; i < osc.t_s.size(); ++i)
      std::printf("q %.4f %.6e\n", osc.t_s[i], osc.quadrupole_m2[i] * 1e6);
  const DampedCosine& f = osc.fit;
  const double sigma_eff = osc.effective_sigma(p, o.radius_m);
  std::printf("RESULT samples %zu  w %.2f rad/s (natural %.2f, Rayleigh %.2f): effective sigma %.5f N/m = %.3f x set;"
              "  decay %.2f 1/s (Lamb %.2f) = %.2f x;  amplitude %.4f mm^2, rms residual %.4f mm^2\n",
              osc.t_s.size(), f.omega_rad_per_s, f.natural_omega(), osc.rayleigh_omega, sigma_eff,
              sigma_eff / o.sigma, f.lambda_per_s, osc.lamb_lambda, f.lambda_per_s / osc.lamb_lambda,
              f.amplitude * 1e6, f.rms_residual * 1e6);
  return osc.t_s.size() * 1e-3 + 1e-9 >= o.seconds ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  FluidParams p = BloodParams();
  p.particle_spacing_m = o.spacing_m;
  p.surface_tension_enabled = true;
  p.surface_tension_n_per_m = o.sigma;
  p.thread_count = 1;
  p.dt_max_s = o.dt_max_s;
  p.adhesion = o.adhesion;
  if (o.viscosity_pa_s >= 0.0) p.dynamic_viscosity_pa_s = o.viscosity_pa_s;
  std::printf("drop R %.2f mm, spacing %.3f mm, sigma %.4f N/m, viscosity %.2e Pa s, dt_max %.3f ms, mode %s\n",
              o.radius_m * 1e3, o.spacing_m * 1e3, o.sigma, p.dynamic_viscosity_pa_s, o.dt_max_s * 1e3,
              o.mode.c_str());
  if (o.mode == "sessile") return Sessile(p, o);
  return o.mode == "static" ? Static(p, o) : Oscillate(p, o);
}
