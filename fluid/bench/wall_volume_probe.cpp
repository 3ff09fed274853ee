// Wall volume probe: the wall volume fraction psi and its gradient as the solver takes
// them (FluidModel::WallVolume: the flat-wall table at the baked volume distance) against
// a fine quadrature of the kernel over the solid, at a flat floor and along the floor's
// edge of the column fluid_probe uses (8 x 8 mm open box, blood, 0.5 mm). The reference
// applies the same flat-wall fit (the solid eroded by wall_shift_m, times wall_scale),
// so at a flat wall the two agree by construction and an edge's difference is the
// baked volume distance's own error.
//
//   wall_volume_probe [--n 200]    (quadrature points per support diameter)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fluid/bench/bench_scenes.h"
#include "fluid/kernels.h"

using namespace ctcr::fluid;
using namespace ctcr::fluid::bench;

namespace {

const Eigen::Vector3d kBoxSize_m(8e-3, 8e-3, 12e-3);  // fluid_probe --scene column

// m: distance from y to the open box cavity [0, size] (no lid).
double DistanceToCavity(const Eigen::Vector3d& y) {
  const Eigen::Vector3d out = (-y).cwiseMax(y - kBoxSize_m).cwiseMax(0.0);
  return Eigen::Vector3d(out.x(), out.y(), std::max(-y.z(), 0.0)).norm();
}

}  // namespace

int main(int argc, char** argv) {
  int n = 200;
  CLI::App app{"Wall volume probe: psi and its gradient as the solver takes them, against a quadrature"};
  app.add_option("--n", n, "Quadrature points per support diameter")->check(CLI::Range(10, 1000))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  FluidParams p;  // blood
  p.particle_spacing_m = 5e-4;
  const Scene sc = MakeBox(p, kBoxSize_m, 1e-9);
  const FluidModel& m = *sc.model;
  const double h = m.support_radius_m(), shift = m.wall_shift_m(), scale = m.wall_scale();
  const CubicKernel k(h);
  // psi and its gradient (1/m) by the midpoint rule on n^3 points over the support's cube.
  auto reference = [&](const Eigen::Vector3d& x, Eigen::Vector3d* grad) {
    const double st = 2.0 * h / n, dv = st * st * st;
    double psi = 0.0;
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < n; ++l) {
          const Eigen::Vector3d o(-h + (i + 0.5) * st, -h + (j + 0.5) * st, -h + (l + 0.5) * st);
          const double r = o.norm();
          if (r >= h) continue;
          // The cell's share of the eroded solid, linear in the distance across it: a
          // sharp cut at cell centres is off by up to half a cell (1% of psi at n 400).
          const double f = std::clamp((DistanceToCavity(x + o) - shift) / st + 0.5, 0.0, 1.0);
          if (f == 0.0) continue;
          psi += f * k.W(r) * dv;
          // grad_x W(|x - y|) with y = x + o: dW/dr (x - y) / r = -dW/dr o / r.
          if (r > 0.0) g -= f * k.dW(r) / r * o * dv;
        }
    *grad = scale * g;
    return scale * psi;
  };
  std::printf("column box 8 x 8 mm, blood, 0.5 mm: h %.3f mm, wall shift %.4f mm, scale %.4f, "
              "reference %d^3 points\n", 1e3 * h, 1e3 * shift, scale, n);
  std::printf("%-26s %8s %8s %7s %22s %22s %9s\n", "point (mm)", "psi", "ref", "ratio",
              "grad (1/m)", "ref grad (1/m)", "z ratio");
  struct Row { const char* where; Eigen::Vector3d p; };
  const Row rows[] = {
      {"floor", {4e-3, 4e-3, 0.089e-3}}, {"floor", {4e-3, 4e-3, 0.116e-3}},
      {"floor", {4e-3, 4e-3, 0.25e-3}},  {"edge", {7.56e-3, 4e-3, 0.089e-3}},
      {"edge", {7.56e-3, 4e-3, 0.116e-3}}, {"edge", {7.56e-3, 4e-3, 0.25e-3}},
      {"edge", {7.75e-3, 4e-3, 0.089e-3}}, {"edge", {7.75e-3, 4e-3, 0.25e-3}},
      {"corner", {7.75e-3, 7.75e-3, 0.25e-3}}};
  for (const Row& r : rows) {
    Eigen::Vector3d g, gr;
    const double psi = m.WallVolume(0, r.p, &g), ref = reference(r.p, &gr);
    char at[64];
    std::snprintf(at, sizeof at, "%s (%.2f %.2f %.3f)", r.where, 1e3 * r.p.x(), 1e3 * r.p.y(),
                  1e3 * r.p.z());
    std::printf("%-26s %8.4f %8.4f %7.3f %7.0f %6.0f %7.0f %7.0f %6.0f %7.0f %9.3f\n", at, psi, ref,
                psi / ref, g.x(), g.y(), g.z(), gr.x(), gr.y(), gr.z(), g.z() / gr.z());
  }
  return 0;
}
