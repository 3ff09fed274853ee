// Frame time of the renderer at 540x540 for the Bowl:
//  - BM_RenderBowl: a synthetic Bowl-like scene, a 3 cm cube with a
//    hemispherical cavity (3.5k triangles), ~14k liquid particles of 0.25 mm
//    radius on a lattice and a 100 mm tube;
//  - BM_RenderTrialBowl: what a trial renders, the world's own scene at its
//    start (default config): the phantom's closed mesh (184k triangles), the
//    seeded liquid (12k particles), the robot's tube, the trial camera.
// Arg opt: 0 draws everything every frame (the reference the savings are
// tested against); 1 culls hidden liquid particles and closed meshes' back
// faces (what a frame costs when the phantom or the camera moves); 2 also
// reuses the meshes' pass of the previous frame (a static phantom under a
// fixed camera, as in most trials).
// For the "one core" figure run with LP_NUM_THREADS=0 (Mesa's llvmpipe then
// rasterises on the calling thread; the CPU column is that thread's time):
//   LP_NUM_THREADS=0 taskset -c 0 build/engine/bench_render
#include "engine/render/paper_camera.h"
#include "engine/render/renderer.h"
#include "engine/world.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

namespace {
using namespace ctcr::engine::render;

constexpr double kCube_m = 0.03;
constexpr double kCavityRadius_m = 0.012;
constexpr double kParticleRadius_m = 0.25e-3;

// Top face at z = 0 with a hemispherical cavity of radius R at the centre;
// the cube's other faces below. Smooth normals in the cavity.
std::shared_ptr<const TriMesh> BowlMesh() {
  auto m = std::make_shared<TriMesh>();
  const int rings = 24, sectors = 64;
  const double h = 0.5 * kCube_m, R = kCavityRadius_m;
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    m->vertices_M.push_back(p.cast<float>());
    m->normals_M.push_back(n.cast<float>());
    return static_cast<std::uint32_t>(m->vertices_M.size() - 1);
  };
  // Cavity: rings from the rim (k = 0) to the bottom.
  std::vector<std::vector<std::uint32_t>> idx(rings + 1);
  for (int k = 0; k <= rings; ++k)
    for (int s = 0; s < sectors; ++s) {
      const double th = 0.5 * M_PI * k / rings, ph = 2 * M_PI * s / sectors;
      const Eigen::Vector3d d(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), -std::sin(th));
      idx[k].push_back(add(R * d, -d));
    }
  for (int k = 0; k < rings; ++k)
    for (int s = 0; s < sectors; ++s) {
      const int s1 = (s + 1) % sectors;
      m->triangles.push_back({idx[k][s], idx[k + 1][s], idx[k + 1][s1]});
      m->triangles.push_back({idx[k][s], idx[k + 1][s1], idx[k][s1]});
    }
  // Top face: fan from the rim out to the square edge (flat normal +z).
  std::vector<std::uint32_t> rim, edge;
  for (int s = 0; s < sectors; ++s) {
    const double ph = 2 * M_PI * s / sectors;
    const Eigen::Vector2d d(std::cos(ph), std::sin(ph));
    const double t = h / std::max(std::abs(d.x()), std::abs(d.y()));
    rim.push_back(add(Eigen::Vector3d(R * d.x(), R * d.y(), 0), Eigen::Vector3d::UnitZ()));
    edge.push_back(add(Eigen::Vector3d(t * d.x(), t * d.y(), 0), Eigen::Vector3d::UnitZ()));
  }
  for (int s = 0; s < sectors; ++s) {
    const int s1 = (s + 1) % sectors;
    m->triangles.push_back({rim[s], edge[s], edge[s1]});
    m->triangles.push_back({rim[s], edge[s1], rim[s1]});
  }
  // Sides: four quads down to z = -2h.
  const Eigen::Vector3d c[4] = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d a = c[i], b = c[(i + 1) % 4], down(0, 0, -kCube_m);
    const Eigen::Vector3d n = (b - a).cross(down).normalized();
    const auto i0 = add(a, n), i1 = add(b, n), i2 = add(b + down, n), i3 = add(a + down, n);
    m->triangles.push_back({i0, i1, i2});
    m->triangles.push_back({i0, i2, i3});
  }
  return m;
}

RenderScene BowlScene() {
  RenderScene scene;
  MeshInstance bowl;
  bowl.mesh = BowlMesh();
  scene.meshes.push_back(bowl);
  LiquidParticles liq;  // a cubic lattice filling the cavity up to 2 mm below the rim
  liq.radius_m = static_cast<float>(kParticleRadius_m);
  const double d = 2.0 * kParticleRadius_m, R = kCavityRadius_m - kParticleRadius_m;
  for (double z = -R; z < -0.004; z += d)
    for (double y = -R; y <= R; y += d)
      for (double x = -R; x <= R; x += d)
        if (x * x + y * y + z * z < R * R) liq.p_W.emplace_back(float(x), float(y), float(z));
  scene.liquids.push_back(liq);
  TubeBody tube;  // 100 mm, from above-right down into the cavity, 1 mm segments
  const Eigen::Vector3d tip(0.004, 0.0, -0.003), dir = Eigen::Vector3d(0.8, 0.0, 0.6).normalized();
  for (int i = 100; i >= 0; --i) tube.p_W_backbone.push_back(tip + dir * (i * 1e-3));
  for (int i = 0; i < 100; ++i) tube.radius_m.push_back(i < 40 ? 1.52e-3 : (i < 75 ? 1.0e-3 : 0.6e-3));
  scene.tubes.push_back(tube);
  return scene;
}

void SetOptimisations(RenderConfig& c, int opt) {
  c.liquid_cull_hidden = c.cull_closed_back_faces = opt >= 1;
  c.reuse_unchanged_meshes = opt >= 2;
}

std::string Label(const RenderRequest& req, int opt) {
  static const char* kOpt[] = {"all drawn", "culled", "culled, mesh pass reused"};
  return std::string(req.labels ? "rgb+depth+labels" : "rgb+depth") + ", " + kOpt[opt];
}

void BM_RenderBowl(benchmark::State& state) {
  RenderConfig config;
  SetOptimisations(config, static_cast<int>(state.range(1)));
  Renderer renderer(config);
  const RenderScene scene = BowlScene();
  const CameraModel cam =
      MakePaperCamera(PaperCameraConfig{}, Eigen::Vector3d(0, 0, -0.005), Eigen::Vector3d::UnitX());
  const RenderRequest req{state.range(0) != 0};
  std::size_t liquid_px = 0;
  RenderOutput out;  // reused, as the world does frame after frame
  renderer.RenderInto(scene, cam.intrinsics, cam.X_W_camera, req, out);  // shader JIT warm-up
  for (auto _ : state) {
    renderer.RenderInto(scene, cam.intrinsics, cam.X_W_camera, req, out);
    benchmark::DoNotOptimize(out.rgb.data());
    if (!out.labels.empty())
      liquid_px = std::count(out.labels.begin(), out.labels.end(), std::uint8_t(Label::kLiquid));
  }
  state.counters["particles"] = static_cast<double>(scene.liquids[0].p_W.size());
  if (req.labels) state.counters["liquid_px"] = static_cast<double>(liquid_px);
  state.SetLabel(Label(req, static_cast<int>(state.range(1))));
}
BENCHMARK(BM_RenderBowl)
    ->ArgNames({"labels", "opt"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

void BM_RenderTrialBowl(benchmark::State& state) {
  static const ctcr::engine::World* world = [] {
    return new ctcr::engine::World(ctcr::engine::WorldConfig{}, ctcr::scenes::LoadScenario("bowl"), 0);
  }();  // built once (seconds): the fluid is seeded and relaxed
  const RenderScene scene = world->MakeRenderScene();
  const CameraModel& cam = world->camera();
  RenderConfig config = ctcr::engine::WorldConfig{}.render;
  SetOptimisations(config, static_cast<int>(state.range(1)));
  Renderer renderer(config);
  const RenderRequest req{state.range(0) != 0};
  RenderOutput out;
  renderer.RenderInto(scene, cam.intrinsics, cam.X_W_camera, req, out);  // upload, JIT
  for (auto _ : state) {
    renderer.RenderInto(scene, cam.intrinsics, cam.X_W_camera, req, out);
    benchmark::DoNotOptimize(out.rgb.data());
  }
  state.counters["particles"] = static_cast<double>(scene.liquids.at(0).p_W.size());
  state.counters["triangles"] = static_cast<double>(scene.meshes.at(0).mesh->triangles.size());
  state.SetLabel(Label(req, static_cast<int>(state.range(1))));
}
BENCHMARK(BM_RenderTrialBowl)
    ->ArgNames({"labels", "opt"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
