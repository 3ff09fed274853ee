// Surface tension probe (not a test): a free drop of blood without gravity in a closed
// box, with the Akinci 2013 cohesion and curvature forces on. Two measurements against
// closed forms, for calibrating FluidParams::surface_tension_n_per_m (fluid/README.md):
//   static:    mean pressure within R/2 of the centre after --seconds; Laplace: 2 sigma / R
//              above the bulk's own cohesive pressure, so compare radii.
//   oscillate: the drop starts in its l = 2 mode (velocity a (-x, -y, 2z)); the period of
//              its quadrupole moment against Rayleigh's 2 pi sqrt(rho R^3 / (8 sigma)).
//   ./build/fluid/drop_probe --mode oscillate --radius_mm 3 --sigma_n_per_m 0.0037
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "fluid/fluid.h"
#include "fluid/shapes.h"

namespace {
using namespace ctcr::fluid;

struct Options {
  std::string mode = "oscillate";
  double radius_m = 3e-3, sigma = 0.056, spacing_m = 5e-4, seconds = 0.4;
  double viscosity_pa_s = -1.0;  // < 0: blood's
  double strain_rate = 5.0;      // 1/s, the l = 2 mode's initial amplitude a
  int every = 10;
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--mode") o.mode = v;
    else if (k == "--radius_mm") o.radius_m = 1e-3 * std::atof(v.c_str());
    else if (k == "--sigma_n_per_m") o.sigma = std::atof(v.c_str());
    else if (k == "--spacing_mm") o.spacing_m = 1e-3 * std::atof(v.c_str());
    else if (k == "--seconds") o.seconds = std::atof(v.c_str());
    else if (k == "--viscosity_pa_s") o.viscosity_pa_s = std::atof(v.c_str());
    else if (k == "--strain_rate") o.strain_rate = std::atof(v.c_str());
    else if (k == "--every") o.every = std::atoi(v.c_str());
    else {
      std::fprintf(stderr, "unknown flag %s\n", k.c_str());
      std::exit(2);
    }
  }
  if (o.mode != "static" && o.mode != "oscillate") {
    std::fprintf(stderr, "--mode: static or oscillate, not %s\n", o.mode.c_str());
    std::exit(2);
  }
  return o;
}

Eigen::Vector3d CentreOfMass(const FluidState& s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < s.size(); ++i) c += s.position(i);
  return c / double(s.size());
}

void ZeroVelocities(FluidState& s) {
  std::fill(s.vx.begin(), s.vx.end(), 0.0);
  std::fill(s.vy.begin(), s.vy.end(), 0.0);
  std::fill(s.vz.begin(), s.vz.end(), 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  FluidParams p = BloodParams();
  p.particle_spacing_m = o.spacing_m;
  p.surface_tension_enabled = true;
  p.surface_tension_n_per_m = o.sigma;
  p.adhesion = 0.0;  // no wall within reach anyway
  p.thread_count = 1;
  if (o.viscosity_pa_s >= 0.0) p.dynamic_viscosity_pa_s = o.viscosity_pa_s;
  const double rho = p.rest_density_kg_per_m3;
  const double L = 2.6 * o.radius_m + 8.0 * p.support_radius();  // walls out of the drop's reach
  const BoxCavitySdf box{Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(L), false};
  const double margin = 2.0 * p.support_radius();
  const RigidBoundaryDesc wall{"box", box, Eigen::Vector3d::Constant(-margin),
                               Eigen::Vector3d::Constant(L + margin), 0.0};
  const FluidModel model(p, {wall});
  const Eigen::Vector3d c = Eigen::Vector3d::Constant(L / 2);
  std::vector<Eigen::Vector3d> p_W;
  const int k = int(std::ceil(o.radius_m / o.spacing_m)) + 1;
  for (int a = -k; a <= k; ++a)
    for (int b = -k; b <= k; ++b)
      for (int e = -k; e <= k; ++e) {
        const Eigen::Vector3d q = o.spacing_m * Eigen::Vector3d(a + 0.5, b + 0.5, e + 0.5);
        if (q.norm() <= o.radius_m) p_W.push_back(c + q);
      }
  FluidState s = MakeState(model, p_W);
  StepInputs in;
  in.dt_s = 1e-3;
  in.gravity_scale = 0.0;
  std::printf("drop R %.2f mm, %ld particles, sigma %.4f N/m, viscosity %.2e Pa s, mode %s\n",
              o.radius_m * 1e3, long(s.size()), o.sigma, p.dynamic_viscosity_pa_s, o.mode.c_str());
  if (o.mode == "oscillate") {
    // Settle the lattice under cohesion first, damping it by zeroing the velocities.
    for (int t = 0; t < 100; ++t) {
      Step(model, s, in);
      if (t % 5 == 4) ZeroVelocities(s);
    }
    ZeroVelocities(s);
    const Eigen::Vector3d c0 = CentreOfMass(s);
    for (int64_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3d r = s.position(i) - c0;
      s.vx[i] = -o.strain_rate * r.x();
      s.vy[i] = -o.strain_rate * r.y();
      s.vz[i] = 2.0 * o.strain_rate * r.z();
    }
  }
  const int steps = int(std::lround(o.seconds / in.dt_s));
  std::vector<double> quad;  // m^2, mean of 2 z^2 - x^2 - y^2 about the centre of mass
  for (int t = 0; t < steps; ++t) {
    const StepResult r = Step(model, s, in);
    if (r.status != FluidStatus::kOk) {
      std::printf("stopped: %s\n", r.message.c_str());
      return 1;
    }
    const Eigen::Vector3d cm = CentreOfMass(s);
    double q = 0.0, r2 = 0.0;
    for (int64_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3d d = s.position(i) - cm;
      q += 2.0 * d.z() * d.z() - d.x() * d.x() - d.y() * d.y();
      r2 += d.squaredNorm();
    }
    quad.push_back(q / double(s.size()));
    if ((t + 1) % o.every != 0) continue;
    const double R = std::sqrt(5.0 / 3.0 * r2 / double(s.size()));  // a solid sphere's
    double p_in = 0.0;
    int n_in = 0;
    for (int64_t i = 0; i < s.size(); ++i)
      if ((s.position(i) - cm).norm() < 0.5 * R) {
        p_in += s.pressure_pa[i];
        ++n_in;
      }
    p_in /= std::max(n_in, 1);
    std::printf("t %.3f s  R %.3f mm  p_in %.2f Pa (2 sigma / R %.2f)  quadrupole %.4f mm^2  vmax %.4f m/s  iters %d\n",
                (t + 1) * in.dt_s, R * 1e3, p_in, 2.0 * o.sigma / R, quad.back() * 1e6,
                r.max_speed_m_per_s, r.solver_iterations);
  }
  if (o.mode == "oscillate") {
    // Extrema of the quadrupole, smoothed by an 11-step moving mean against the particles'
    // noise; extrema closer than 15 ms are one.
    const int half = 5;
    std::vector<double> sm(quad.size(), 0.0);
    for (size_t t = half; t + half < quad.size(); ++t)
      for (int d = -half; d <= half; ++d) sm[t] += quad[t + d] / (2 * half + 1);
    std::vector<double> ext;
    for (size_t t = half + 1; t + half + 1 < sm.size(); ++t) {
      const bool is_ext = (sm[t] > sm[t - 1] && sm[t] >= sm[t + 1]) || (sm[t] < sm[t - 1] && sm[t] <= sm[t + 1]);
      if (is_ext && (ext.empty() || (t + 1) * in.dt_s - ext.back() > 0.015)) ext.push_back((t + 1) * in.dt_s);
    }
    const double rayleigh = 2.0 * std::numbers::pi * std::sqrt(rho * std::pow(o.radius_m, 3) / (8.0 * o.sigma));
    std::printf("extrema at");
    for (double e : ext) std::printf(" %.3f", e);
    std::printf(" s\n");
    if (ext.size() >= 3) {
      const double period = 2.0 * (ext.back() - ext.front()) / double(ext.size() - 1);
      const double w = 2.0 * std::numbers::pi / period;
      const double sigma_eff = w * w * rho * std::pow(o.radius_m, 3) / 8.0;
      std::printf("RESULT period %.1f ms, Rayleigh %.1f ms: effective sigma %.5f N/m = %.3f x set\n",
                  period * 1e3, rayleigh * 1e3, sigma_eff, sigma_eff / o.sigma);
    } else {
      std::printf("RESULT fewer than 3 extrema: no period (Rayleigh %.1f ms)\n", rayleigh * 1e3);
    }
  }
  return 0;
}
