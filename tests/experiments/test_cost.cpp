// What a trial costs: the estimate that splits an array job and orders --jobs, and the
// balance it gives Table II's 32 trials.
#include "experiments/cost.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "experiments/record_io.h"
#include "experiments/selection.h"
#include "test_support.h"

namespace ctcr::experiments {
namespace {

using testing::SourceDir;
using testing::TempDir;

// Issue 40: no shard of Table II gets more than about 1.3x the mean. At /16 one Terrain
// Curved trial alone (4.6 mL x 180 s) is 1.31x the mean, the least any split can give;
// the bound leaves that and no more.
constexpr double kMaxShardOverMean = 1.32;
// Relative slack of a comparison of sums of doubles.
constexpr double kSumRel = 1e-12;

std::vector<PlannedTrial> Table2() {
  return ExpandTrials(LoadPlans({SourceDir() + "/experiments/table2.yaml"}));
}

PlannedTrial Trial(const std::string& scenario) {
  PlannedTrial t;
  t.spec = {scenario, scenario, 0, 1, MakeTrialId(scenario, 0, 1)};
  return t;
}

TEST(Cost, ParticlesAreTheLiquidOverTheSpacingCubed) {
  PlannedTrial t = Trial("bowl");  // 1.5 mL at the scenario's 0.5 mm
  EXPECT_NEAR(EstimatedParticles(t), 12000.0, 12000.0 * kSumRel);  // as the records count
  t.config.world.resolution = "spacing";
  t.config.world.particle_spacing_mm = 1.0;
  EXPECT_NEAR(EstimatedParticles(t), 1500.0, 1500.0 * kSumRel);
  t.config.sim_time_cap_s = 60.0;
  EXPECT_NEAR(EstimatedCost(t), 1500.0 * 60.0, 1500.0 * 60.0 * kSumRel);
  EXPECT_THROW(EstimatedParticles(Trial("cup")), std::invalid_argument);
}

TEST(Cost, MeasuredWallTimesWinAndScaleTheEstimates) {
  const std::vector<PlannedTrial> v = {Trial("bowl"), Trial("two_spheres")};
  const std::vector<double> est = TrialCosts(v);
  // Only the Bowl was measured: 50 s. The Two Spheres estimate is scaled by 50 s over the
  // Bowl's estimate.
  const std::vector<double> c = TrialCosts(v, {{"bowl-p0-s1", 50.0}});
  EXPECT_EQ(c[0], 50.0);
  EXPECT_NEAR(c[1], est[1] * 50.0 / est[0], c[1] * kSumRel);
}

TEST(Cost, MeasuredWallSecondsComeFromRecordsNotFailedOnes) {
  TempDir d;
  TrialRecord ok;
  ok.spec = Trial("bowl").spec;
  ok.status = "finished";
  TrialRecord bad = ok;
  bad.spec = Trial("two_spheres").spec;
  bad.status = "failed";
  WriteFileAtomic(RecordPath(d.path(), ok.spec.trial_id), RecordToJson(ok, "{}", 41.5));
  WriteFileAtomic(RecordPath(d.path(), bad.spec.trial_id), RecordToJson(bad, "{}", 3.0));
  const auto m = MeasuredWallSeconds({d.path()});
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m.at("bowl-p0-s1"), 41.5);
}

TEST(Cost, LongestFirstIsStable) {
  EXPECT_EQ(LongestFirst({2, 7, 2, 9}), (std::vector<std::size_t>{3, 1, 0, 2}));
}

// The split that the issue asks for: Table II at /8 and /16, by estimated cost.
TEST(Cost, Table2ShardsStayWithinAboutOnePointThreeOfTheMean) {
  const auto trials = Table2();
  ASSERT_EQ(trials.size(), 32u);
  const std::vector<double> costs = TrialCosts(trials);
  const double total = std::accumulate(costs.begin(), costs.end(), 0.0);
  const double largest = *std::max_element(costs.begin(), costs.end());
  for (int n : {8, 16}) {
    const std::vector<int> shard_of = AssignShards(costs, n);
    std::vector<double> load(static_cast<std::size_t>(n), 0.0);
    std::vector<int> count(static_cast<std::size_t>(n), 0);
    for (std::size_t i = 0; i < costs.size(); ++i) {
      load[static_cast<std::size_t>(shard_of[i])] += costs[i];
      ++count[static_cast<std::size_t>(shard_of[i])];
    }
    const double mean = total / n;
    const double worst = *std::max_element(load.begin(), load.end());
    EXPECT_LE(worst, kMaxShardOverMean * mean) << "/" << n << ": " << worst / mean << "x the mean";
    for (int k = 0; k < n; ++k) EXPECT_GT(count[static_cast<std::size_t>(k)], 0) << k << "/" << n;
    // At /16 the worst shard is one Terrain Curved trial alone: as good as a split can be.
    if (n == 16) {
      EXPECT_NEAR(worst, largest, largest * kSumRel);
    }
  }
}

// What the cost split replaced: round robin put a Bowl and a Terrain Curved trial on
// each of shards 0-7 at /16 (issue 40).
TEST(Cost, RoundRobinWasWorse) {
  const auto trials = Table2();
  const std::vector<double> costs = TrialCosts(trials);
  const double mean = std::accumulate(costs.begin(), costs.end(), 0.0) / 16;
  std::vector<double> rr(16, 0.0);
  for (std::size_t i = 0; i < costs.size(); ++i) rr[i % 16] += costs[i];
  EXPECT_GT(*std::max_element(rr.begin(), rr.end()), kMaxShardOverMean * mean);
}

}  // namespace
}  // namespace ctcr::experiments
