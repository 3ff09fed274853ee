// One controller cycle at 540x540 on one core: segmentation (blood, tube and
// rings), tip estimate, decision and IK. Goal: >= 60 Hz (the paper: 4-7 Hz).
//
//   build-controller/controller/bench_controller --benchmark_min_time=2
//
// The frame is painted (tests/controller/synthetic_frames.h): a liquid disc
// and the tube at the nominal model's tip, the controller held in Suction
// Liquid with the green ring visible, so every cycle issues a step down and
// runs the IK.
#include <cmath>

#include <benchmark/benchmark.h>

#include "controller/blood_segmentation.h"
#include "controller/colour_segmenter.h"
#include "controller/controller.h"
#include "controller/tip_estimator.h"
#include "robot/kinematics.h"
#include "tests/controller/synthetic_frames.h"

namespace {

using namespace ctcr;
using controller::testing::LiquidDisc;
using controller::testing::SyntheticScene;

struct Setup {
  robot::CtcrModel model;
  SyntheticScene scene;
  controller::testing::SyntheticFrame painted;
  robot::Joints q;

  Setup() : q(model.Home()) {
    const robot::FkResult fk = robot::SolveFk(model, q, nullptr);
    const Eigen::Vector3d p = fk.X_B_tip.translation();
    // Tip 0.5 mm above a 6 mm pool: green visible, liquid around the tip.
    scene.liquid.push_back(LiquidDisc{p.y(), p.z(), 0.006, p.x() + 0.0005, true});
    scene.tool.present = true;
    scene.tool.p_B_tip = p;
    scene.tool.tangent_B = fk.X_B_tip.linear().col(2);
    painted = controller::testing::Paint(scene, 0.0);
  }
};

const Setup& S() {
  static const Setup s;
  return s;
}

void BM_BloodSegmentation(benchmark::State& state) {
  const controller::BloodSegmentationConfig cfg;
  for (auto _ : state) {
    auto b = controller::SegmentBlood(S().painted.frame, S().scene.calib, cfg);
    benchmark::DoNotOptimize(b.p_B_target);
  }
}
BENCHMARK(BM_BloodSegmentation)->Unit(benchmark::kMillisecond);

void BM_ColourSegmenterAndTip(benchmark::State& state) {
  const controller::ColourSegmenter seg;
  for (auto _ : state) {
    const auto masks = seg.Segment(S().painted.frame);
    auto t = controller::EstimateTip(masks, S().painted.frame, S().scene.calib,
                                     controller::TipEstimatorConfig{}, Eigen::Vector3d::UnitZ());
    benchmark::DoNotOptimize(t.p_B_tip);
  }
}
BENCHMARK(BM_ColourSegmenterAndTip)->Unit(benchmark::kMillisecond);

void BM_ControllerCycle(benchmark::State& state) {
  controller::ControllerConfig cfg;
  // The joints never move here, so the "previous motion done" gate is opened
  // to make every cycle decide and solve IK.
  cfg.motion_done_tolerance_rad = 1.0;
  cfg.motion_done_tolerance_mm = 50.0;
  // The tip sits 0.5 mm above the pool and never moves: arrive at once.
  cfg.decision.hover_height_mm = 0.5;
  cfg.decision.arrive_tolerance_mm = 3.0;
  controller::Controller ctrl(cfg, S().scene.calib, S().model);
  controller::Frame frame = S().painted.frame;
  double t = 0.0;
  // Home -> Move to Liquid -> Suction Liquid on the same frame.
  for (int i = 0; i < 50 && ctrl.state() != controller::ControlState::kSuctionLiquid; ++i) {
    frame.stamp_s = (t += 1.0 / 30.0);
    ctrl.Step(&frame, S().q);
  }
  if (ctrl.state() != controller::ControlState::kSuctionLiquid) {
    state.SkipWithError("controller did not reach Suction Liquid");
    return;
  }
  int ik_runs = 0;
  for (auto _ : state) {
    frame.stamp_s = (t += 1.0 / 30.0);
    const controller::Decision d = ctrl.Step(&frame, S().q);
    ik_runs += d.ik_attempted;
    benchmark::DoNotOptimize(d.q_target);
  }
  state.counters["ik_fraction"] =
      benchmark::Counter(static_cast<double>(ik_runs) / static_cast<double>(state.iterations()));
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                            benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControllerCycle)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
