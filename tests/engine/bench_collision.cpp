// Cost of one collision check: a 50-capsule tube (1 mm capsules, r 0.5 mm)
// hanging vertically over the Bowl, tip above the rim, inside the cavity,
// and pressed into the bowl's floor; with and without the clearance; plus
// building the collider.
#include <benchmark/benchmark.h>

#include "engine/collision.h"
#include "scenes/scenario.h"

namespace {

using ctcr::engine::CollisionTube;
using ctcr::engine::PhantomCollider;
using ctcr::engine::TubeCapsule;

constexpr double kCellM = 0.5e-3;  // mesher cell, m

const ctcr::scenes::Phantom& Bowl() {
  static const ctcr::scenes::Phantom p(ctcr::scenes::LoadScenario("bowl").phantom);
  return p;
}

std::vector<TubeCapsule> Tube(double tip_z_m) {
  std::vector<TubeCapsule> body;
  for (int i = 0; i < 50; ++i) {
    const double za = tip_z_m + (50 - i) * 1e-3, zb = tip_z_m + (49 - i) * 1e-3;
    body.push_back({Eigen::Vector3d(2e-3, 0, za), Eigen::Vector3d(2e-3, 0, zb), 0.5e-3,
                    CollisionTube::kOuter, i * 1e-3, (i + 1) * 1e-3});
  }
  return body;
}

void BM_Check(benchmark::State& state) {
  static const PhantomCollider collider(Bowl(), kCellM);
  const double tip_z_m = state.range(0) * 1e-4;  // range in 0.1 mm
  const std::vector<TubeCapsule> body = Tube(tip_z_m);
  for (auto _ : state) benchmark::DoNotOptimize(collider.Check(body));
  state.SetLabel(collider.Check(body).in_contact ? "contact" : "clearance");
}
BENCHMARK(BM_Check)->Arg(50)->Arg(-50)->Arg(-96)->Unit(benchmark::kMillisecond);

// What a world step asks: contacts only, no clearance.
void BM_CheckContactsOnly(benchmark::State& state) {
  static const PhantomCollider collider(Bowl(), kCellM);
  const std::vector<TubeCapsule> body = Tube(state.range(0) * 1e-4);
  ctcr::engine::CollisionRequest req;
  req.compute_clearance = false;
  for (auto _ : state) benchmark::DoNotOptimize(collider.Check(body, req));
  state.SetLabel(collider.Check(body, req).in_contact ? "contact" : "apart");
}
BENCHMARK(BM_CheckContactsOnly)->Arg(50)->Arg(-50)->Arg(-96)->Unit(benchmark::kMicrosecond);

void BM_BuildCollider(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(PhantomCollider(Bowl(), kCellM));
}
BENCHMARK(BM_BuildCollider)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
