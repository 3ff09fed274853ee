// Speed of the robot library (Google Benchmark). Goals (issue 3): warm FK
// < 50 us, Jacobian < 0.5 ms, table query < 50 us, on one core; (issue 36)
// a warm loaded solve under 3x the warm unloaded FK on the same path.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "robot/hybrid_ik.h"
#include "robot/jacobian.h"
#include "robot/joint_limits.h"
#include "robot/kinematics.h"
#include "robot/lookup_table.h"
#include "robot/statics.h"
#include "robot/wdls.h"

namespace {

using namespace ctcr::robot;

std::vector<Joints> Samples(const CtcrModel& m, int n) {
  JointSampler s(m);
  std::mt19937_64 rng(1);
  std::vector<Joints> q(n);
  for (auto& x : q) x = s.Sample(rng);
  return q;
}

// Cold: unrelated random joints, no warm start.
void BM_FkCold(benchmark::State& st) {
  const CtcrModel m;
  const auto qs = Samples(m, 256);
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(SolveFk(m, qs[i++ % qs.size()], nullptr, FkOutput::kTipOnly));
}
BENCHMARK(BM_FkCold);

// Warm: a joint path moving like the actuators in one 1 ms engine step
// (~0.5 mrad and ~5 um per step), with and without the backbone.
void WarmPath(benchmark::State& st, FkOutput out) {
  const CtcrModel m;
  Joints q = Samples(m, 1)[0];
  FkState fs;
  SolveFk(m, q, &fs, out);
  Joints dq;
  dq << 5e-4, -5e-4, 5e-4, -5e-6, -5e-6, -5e-6;
  int k = 0;
  for (auto _ : st) {
    if (++k % 400 == 0) dq = -dq;  // oscillate, stay inside the limits
    q = ProjectToLimits(m, q + dq);
    benchmark::DoNotOptimize(SolveFk(m, q, &fs, out));
  }
}
void BM_FkWarmTipOnly(benchmark::State& st) { WarmPath(st, FkOutput::kTipOnly); }
void BM_FkWarmBackbone(benchmark::State& st) { WarmPath(st, FkOutput::kBackbone); }
BENCHMARK(BM_FkWarmTipOnly);
BENCHMARK(BM_FkWarmBackbone);

// The same path with 0.1 N at the tip (base x), warm: what a contact solve
// repeats each step. Compare with BM_FkWarm* of the same run.
void WarmLoadedPath(benchmark::State& st, FkOutput out) {
  const CtcrModel m;
  Joints q = Samples(m, 1)[0];
  StaticsState ss;
  const Eigen::Vector3d F(0.1, 0.0, 0.0);
  SolveStatics(m, q, {{TipArcLength(m, q), F}}, &ss, out);
  Joints dq;
  dq << 5e-4, -5e-4, 5e-4, -5e-6, -5e-6, -5e-6;
  int k = 0;
  for (auto _ : st) {
    if (++k % 400 == 0) dq = -dq;
    q = ProjectToLimits(m, q + dq);
    benchmark::DoNotOptimize(SolveStatics(m, q, {{TipArcLength(m, q), F}}, &ss, out));
  }
  st.counters["failures"] = double(ss.failures);
}
void BM_StaticsWarmTipOnly(benchmark::State& st) { WarmLoadedPath(st, FkOutput::kTipOnly); }
void BM_StaticsWarmBackbone(benchmark::State& st) { WarmLoadedPath(st, FkOutput::kBackbone); }
BENCHMARK(BM_StaticsWarmTipOnly);
BENCHMARK(BM_StaticsWarmBackbone);

// Cold: unrelated random joints, 0.1 N at the tip, no warm start.
void BM_StaticsCold(benchmark::State& st) {
  const CtcrModel m;
  const auto qs = Samples(m, 256);
  std::size_t i = 0;
  for (auto _ : st) {
    const Joints& q = qs[i++ % qs.size()];
    benchmark::DoNotOptimize(
        SolveStatics(m, q, {{TipArcLength(m, q), Eigen::Vector3d(0.1, 0, 0)}}, nullptr, FkOutput::kTipOnly));
  }
}
BENCHMARK(BM_StaticsCold);

// The compliance between two contact points (a contact solve's iteration), warm.
void BM_ComplianceTwoContacts(benchmark::State& st) {
  const CtcrModel m;
  const Joints q = m.Home();
  const double s_tip = TipArcLength(m, q);
  StaticsState ss;
  const std::vector<PointForce> loads = {{0.8 * s_tip, Eigen::Vector3d(0, 0.02, 0)},
                                         {s_tip, Eigen::Vector3d(0.05, 0, 0.05)}};
  for (auto _ : st) benchmark::DoNotOptimize(ComputeCompliance(m, q, loads, {}, &ss, FkOutput::kTipOnly));
}
BENCHMARK(BM_ComplianceTwoContacts);

void BM_Jacobian(benchmark::State& st) {
  const CtcrModel m;
  const auto qs = Samples(m, 64);
  FkState fs;
  std::size_t i = 0;
  for (auto _ : st) {
    fs.has_warm_start = false;  // each q unrelated: includes a cold solve
    benchmark::DoNotOptimize(ComputeTipJacobian(m, qs[i++ % qs.size()], &fs));
  }
}
BENCHMARK(BM_Jacobian);

void BM_JacobianWarm(benchmark::State& st) {
  const CtcrModel m;
  const Joints q = m.Home();
  FkState fs;
  for (auto _ : st) benchmark::DoNotOptimize(ComputeTipJacobian(m, q, &fs));
}
BENCHMARK(BM_JacobianWarm);

void BM_WdlsStep(benchmark::State& st) {
  const CtcrModel m;
  const WdlsConfig cfg;
  const JacobianResult jr = ComputeTipJacobian(m, m.Home(), nullptr);
  Eigen::Matrix<double, 6, 1> v0 = Eigen::Matrix<double, 6, 1>::Zero();
  v0.head<3>() << 1e-3, 0, 0;
  for (auto _ : st) benchmark::DoNotOptimize(WdlsStep(m, cfg, jr.J_B, m.Home(), v0));
}
BENCHMARK(BM_WdlsStep);

// One IK solve as the controller uses it: current tip + 3 mm, warm, no table.
void BM_IkControllerStep(benchmark::State& st) {
  const CtcrModel m;
  const HybridIk ik(m);
  FkState fs;
  const Eigen::Vector3d tip = SolveFk(m, m.Home(), &fs, FkOutput::kTipOnly).X_B_tip.translation();
  IkRequest req;
  req.q_current = m.Home();
  req.p_B_target = tip + Eigen::Vector3d(2e-3, 1e-3, -2e-3);
  for (auto _ : st) benchmark::DoNotOptimize(ik.Solve(req, &fs));
}
BENCHMARK(BM_IkControllerStep)->Unit(benchmark::kMicrosecond);

void BM_TableQuery(benchmark::State& st) {
  const CtcrModel m;
  LookupTableConfig cfg;
  cfg.num_samples = 100000;
  const LookupTable t = LookupTable::Build(m, cfg);
  const auto qs = Samples(m, 256);
  std::vector<Eigen::Vector3d> targets;
  for (const auto& q : qs) targets.push_back(SolveFk(m, q, nullptr, FkOutput::kTipOnly).X_B_tip.translation());
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(t.Query(targets[i % targets.size()], m.Home()));
    ++i;
  }
}
BENCHMARK(BM_TableQuery);

void BM_TableBuild(benchmark::State& st) {
  const CtcrModel m;
  LookupTableConfig cfg;
  cfg.num_samples = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(LookupTable::Build(m, cfg));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_TableBuild)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
