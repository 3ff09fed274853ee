// scene_obj: meshes a scenario's phantom, writes it as OBJ (mm) and prints the
// figures that scenes/README.md records (volumes, fill level, particle counts).
//   scene_obj bowl --out bowl.obj --cell-mm 0.25

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "scenes/fill.h"
#include "scenes/phantom.h"
#include "scenes/scenario.h"

int main(int argc, char** argv) {
  CLI::App app{"Write a scenario's phantom mesh as OBJ and print its volumes"};
  std::string scenario = "bowl";
  std::string out;
  double cell_mm = 0.25;
  app.add_option("scenario", scenario, "Scenario name (bowl, two_spheres, terrain_flat, "
                                       "terrain_curved) or path to a scenario YAML");
  app.add_option("--out", out, "OBJ file to write (default: <name>.obj)");
  app.add_option("--cell-mm", cell_mm, "Mesher grid cell, mm")->check(CLI::Range(0.05, 5.0));
  CLI11_PARSE(app, argc, argv);
  try {
    const ctcr::scenes::ScenarioSpec spec = ctcr::scenes::LoadScenario(scenario);
    const ctcr::scenes::Phantom phantom(spec.phantom);
    const ctcr::scenes::TriangleMesh mesh = phantom.Mesh(cell_mm * 1e-3);
    if (out.empty()) out = spec.name + ".obj";
    mesh.WriteObj(out);
    const ctcr::scenes::CavityProfile profile(phantom);
    const double cube = std::pow(phantom.cube_size_m(), 3);
    const double level = profile.LevelForVolume(spec.LiquidVolume());
    std::printf("scenario %s -> %s\n", spec.name.c_str(), out.c_str());
    std::printf("mesh: %zu vertices, %zu triangles, watertight %s\n", mesh.vertices.size(),
                mesh.triangles.size(), mesh.IsWatertight() ? "yes" : "NO");
    std::printf("cavity volume: %.4f mL (integrated), %.4f mL (cube - mesh)\n",
                profile.Capacity() * 1e6, (cube - mesh.Volume()) * 1e6);
    std::printf("deepest cavity point z = %.3f mm\n", profile.BottomZ() * 1e3);
    std::printf("liquid %.3f mL -> fill level z = %.3f mm (%.3f mm below the top face)\n",
                spec.liquid_volume_mL, level * 1e3, -level * 1e3);
    for (const char* preset : {"default", "paper"}) {
      ctcr::scenes::ScenarioSpec s = spec;
      s.resolution = preset;
      const double h = s.ParticleSpacing();
      std::printf("particles at %-7s (%.3f mm): ~%.0f\n", preset, h * 1e3,
                  spec.LiquidVolume() / (h * h * h));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scene_obj: %s\n", e.what());
    return 1;
  }
  return 0;
}
