// Plan files: the shipped plans load as the paper's trials, and bad keys or
// values are rejected naming the file, the key and the allowed range.
#include "experiments/plan.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "tests/experiments/test_support.h"

namespace ctcr::experiments {
namespace {

using testing::SourceDir;
using testing::TempDir;
using testing::WriteText;

// Paper: 8 trials per scenario = 4 placements x 2 seeds.
constexpr int kPaperTrialsPerScenario = 8;
constexpr int kPaperPlacements = 4;

std::string Plan(const std::string& name) { return SourceDir() + "/experiments/" + name; }

std::string ErrorOf(const std::string& path) {
  try {
    LoadPlanFile(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Plan, EachScenarioPlanHoldsThePapersEightTrials) {
  for (const std::string s : {"bowl", "two_spheres", "terrain_flat", "terrain_curved"}) {
    auto plans = LoadPlanFile(Plan(s + ".yaml"));
    ASSERT_EQ(plans.size(), 1u) << s;
    EXPECT_EQ(plans[0].scenario, s);
    EXPECT_EQ(plans[0].name, s);
    ASSERT_EQ(plans[0].trials.size(), static_cast<std::size_t>(kPaperTrialsPerScenario)) << s;
    std::set<int> placements;
    std::set<std::string> ids;
    for (const auto& t : plans[0].trials) {
      placements.insert(t.placement);
      ids.insert(t.trial_id);
      EXPECT_EQ(t.scenario, s);
    }
    EXPECT_EQ(placements.size(), static_cast<std::size_t>(kPaperPlacements)) << s;
    EXPECT_EQ(ids.size(), plans[0].trials.size()) << "trial ids must be unique in " << s;
    EXPECT_EQ(plans[0].trials[0].trial_id, s + "-p0-s1");
  }
}

TEST(Plan, Table2IncludesAllFourScenarios) {
  auto plans = LoadPlanFile(Plan("table2.yaml"));
  ASSERT_EQ(plans.size(), 4u);
  std::set<std::string> scenarios;
  for (const auto& p : plans) scenarios.insert(p.scenario);
  EXPECT_EQ(scenarios, (std::set<std::string>{"bowl", "two_spheres", "terrain_flat",
                                              "terrain_curved"}));
  EXPECT_EQ(ExpandTrials(plans).size(), 4u * kPaperTrialsPerScenario);
}

TEST(Plan, EveryShippedPlanLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(SourceDir() + "/experiments")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_EQ(ErrorOf(e.path().string()), "") << e.path();
    ++n;
  }
  EXPECT_GE(n, 13);  // the plans shipped when this test was written
}

TEST(Plan, Table2SleepsAndThePlansOfOlderRecordsStayAwake) {
  // The world's fluid sleeps by default (engine::SleepsWhenStill); the film and no-slip
  // plans keep it awake so that they still reproduce their reference records.
  for (const auto& plan : LoadPlanFile(Plan("table2.yaml"))) {
    EXPECT_EQ(plan.trial.world.fluid.sleep_speed_m_per_s, 0.02) << plan.scenario;
  }
  for (const char* file : {"bowl_film.yaml", "table2_film.yaml", "table2_coarse_film.yaml",
                           "table2_coarse_no_slip.yaml"}) {
    for (const auto& plan : LoadPlanFile(Plan(file))) {
      EXPECT_EQ(plan.trial.world.fluid.sleep_speed_m_per_s, 0.0) << file << " " << plan.scenario;
    }
  }
}

TEST(Plan, QuickTable2OverridesEveryIncludedPlanAndKeepsTheRest) {
  // table2_quick includes table2_coarse, which includes table2: overrides from
  // both levels reach every scenario plan.
  auto plans = LoadPlanFile(Plan("table2_quick.yaml"));
  auto coarse = LoadPlanFile(Plan("table2_coarse.yaml"));
  auto full = LoadPlanFile(Plan("table2.yaml"));
  ASSERT_EQ(plans.size(), full.size());
  ASSERT_EQ(coarse.size(), full.size());
  for (std::size_t i = 0; i < plans.size(); ++i) {
    EXPECT_EQ(plans[i].trial.sim_time_cap_s, 60.0);
    EXPECT_EQ(coarse[i].trial.sim_time_cap_s, full[i].trial.sim_time_cap_s);  // own caps
    for (const auto* p : {&plans[i], &coarse[i]}) {
      EXPECT_EQ(p->trial.world.resolution, "spacing");  // a nested override
      EXPECT_EQ(p->trial.world.particle_spacing_mm, 1.0);
      EXPECT_EQ(p->trials.size(), full[i].trials.size());
    }
    EXPECT_NE(full[i].trial.sim_time_cap_s, 60.0) << "the override must not come from the leaf";
    EXPECT_EQ(full[i].trial.world.resolution, "scenario");
    // Keys the override does not name keep the included plan's values.
    EXPECT_EQ(plans[i].trial.world.dt_s, full[i].trial.world.dt_s);
  }
}

TEST(Plan, UnknownTopLevelKeyNamesFileKeyAndAllowedKeys) {
  TempDir d;
  WriteText(d / "p.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\ntrails: []\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find(d / "p.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find(":4"), std::string::npos) << "line of the bad key: " << e;
  EXPECT_NE(e.find("'trails'"), std::string::npos) << e;
  EXPECT_NE(e.find("placements"), std::string::npos) << "allowed keys listed: " << e;
}

TEST(Plan, UnknownTrialKeyIsRejectedWithItsPath) {
  TempDir d;
  WriteText(d / "p.yaml",
            "scenario: bowl\nplacements: [0]\nseeds: [1]\ntrial:\n  sim_time_cap: 10\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find(d / "p.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'trial.sim_time_cap'"), std::string::npos) << e;
  EXPECT_NE(e.find("sim_time_cap_s"), std::string::npos) << "allowed keys listed: " << e;
}

TEST(Plan, OutOfRangeValueNamesFileKeyValueAndRange) {
  TempDir d;
  WriteText(d / "p.yaml",
            "scenario: bowl\nplacements: [0]\nseeds: [1]\ntrial:\n  sim_time_cap_s: 0.5\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find(d / "p.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'trial.sim_time_cap_s'"), std::string::npos) << e;
  EXPECT_NE(e.find("0.5"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 3600]"), std::string::npos) << e;
}

// A placement is bounded by its scenario's own placements (the Bowl's four), not by a
// constant: a fifth that a user adds to scenes/data is then accepted.
TEST(Plan, PlacementOutsideTheScenariosOwnIsRejected) {
  TempDir d;
  WriteText(d / "p.yaml", "scenario: bowl\ntrials:\n  - {placement: 4, seed: 1}\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find("'trials[0].placement'"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 3]"), std::string::npos) << e;
  EXPECT_NE(e.find("'bowl' has 4 placements"), std::string::npos) << e;
  WriteText(d / "q.yaml", "scenario: bowl\nplacements: [0, 7]\nseeds: [1]\n");
  e = ErrorOf(d / "q.yaml");
  EXPECT_NE(e.find("'placements'"), std::string::npos) << e;
  EXPECT_NE(e.find("placement 7"), std::string::npos) << e;
}

TEST(Plan, UnknownScenarioListsTheChoices) {
  TempDir d;
  WriteText(d / "p.yaml", "scenario: cup\nplacements: [0]\nseeds: [1]\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find("'scenario'"), std::string::npos) << e;
  EXPECT_NE(e.find("'cup'"), std::string::npos) << e;
  EXPECT_NE(e.find("terrain_curved"), std::string::npos) << e;
}

TEST(Plan, BadOverrideInAnIncludingFileNamesThatFile) {
  TempDir d;
  WriteText(d / "leaf.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\n");
  WriteText(d / "top.yaml", "include: [leaf.yaml]\ntrial:\n  sim_time_cap_s: 4000\n");
  std::string e = ErrorOf(d / "top.yaml");
  EXPECT_NE(e.find(d / "top.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'trial.sim_time_cap_s'"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 3600]"), std::string::npos) << e;
}

TEST(Plan, IncludeOverridesApplyOutermostLast) {
  TempDir d;
  WriteText(d / "sub/leaf.yaml",
            "scenario: bowl\nplacements: [0]\nseeds: [1]\n"
            "trial: {sim_time_cap_s: 10}\n");
  WriteText(d / "sub/mid.yaml", "include: [leaf.yaml]\ntrial: {sim_time_cap_s: 20}\n");
  WriteText(d / "top.yaml", "include: [sub/mid.yaml]\ntrial: {sim_time_cap_s: 30}\n");
  auto plans = LoadPlanFile(d / "top.yaml");
  ASSERT_EQ(plans.size(), 1u);
  EXPECT_EQ(plans[0].trial.sim_time_cap_s, 30.0);
  auto mid = LoadPlanFile(d / "sub/mid.yaml");
  EXPECT_EQ(mid[0].trial.sim_time_cap_s, 20.0);
  WriteText(d / "plain.yaml", "include: [sub/leaf.yaml]\n");
  EXPECT_EQ(LoadPlanFile(d / "plain.yaml")[0].trial.sim_time_cap_s, 10.0)
      << "without overrides the leaf's value stays";
}

TEST(Plan, ExplicitTrialsAndCrossProductCombineAndDuplicatesAreRejected) {
  TempDir d;
  WriteText(d / "p.yaml",
            "name: x\nscenario: bowl\nplacements: [0, 1]\nseeds: [5]\n"
            "trials:\n  - {placement: 2, seed: 9}\n");
  auto plans = LoadPlanFile(d / "p.yaml");
  ASSERT_EQ(plans[0].trials.size(), 3u);
  EXPECT_EQ(plans[0].trials[2].trial_id, "x-p2-s9");
  WriteText(d / "dup.yaml",
            "scenario: bowl\nplacements: [0]\nseeds: [5]\ntrials:\n  - {placement: 0, seed: 5}\n");
  EXPECT_NE(ErrorOf(d / "dup.yaml").find("duplicate trial dup-p0-s5"), std::string::npos);
}

// Wrong without looking wrong (issue 39): a missing seed read as 0, a seed past 2^53
// rounded to its neighbour, a repeated key's second value never checked.
TEST(Plan, ATrialEntryNeedsBothItsKeys) {
  TempDir d;
  WriteText(d / "p.yaml", "scenario: bowl\ntrials:\n  - {placement: 1}\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find("'trials[0]'"), std::string::npos) << e;
  EXPECT_NE(e.find("seed: missing (required)"), std::string::npos) << e;
  WriteText(d / "q.yaml", "scenario: bowl\ntrials:\n  - {seed: 3}\n");
  e = ErrorOf(d / "q.yaml");
  EXPECT_NE(e.find("placement: missing (required)"), std::string::npos) << e;
}

TEST(Plan, SeedsAreExactAndPast2To53Refused) {
  TempDir d;
  WriteText(d / "p.yaml", "scenario: bowl\nplacements: [0]\nseeds: [9007199254740993]\n");
  const std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find("value 9007199254740993 is out of range"), std::string::npos) << e;
  WriteText(d / "q.yaml", "scenario: bowl\nplacements: [0]\nseeds: [9007199254740991]\n");
  EXPECT_EQ(LoadPlanFile(d / "q.yaml")[0].trials[0].seed, 9007199254740991ULL);
}

TEST(Plan, ARepeatedKeyIsRefusedNamingBothLines) {
  TempDir d;
  WriteText(d / "p.yaml",
            "scenario: bowl\nplacements: [0]\nseeds: [1]\ntrial:\n  sim_time_cap_s: 5\n"
            "  sim_time_cap_s: 0\n");
  std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find("'sim_time_cap_s' appears twice"), std::string::npos) << e;
  EXPECT_NE(e.find("lines 5 and 6"), std::string::npos) << e;
  WriteText(d / "q.yaml", "scenario: bowl\nscenario: two_spheres\nplacements: [0]\nseeds: [1]\n");
  e = ErrorOf(d / "q.yaml");
  EXPECT_NE(e.find("lines 1 and 2"), std::string::npos) << e;
}

TEST(Plan, APlanTooLargeIsRefusedBeforeItsTrialsAreMade) {
  TempDir d;
  std::string seeds = "seeds: [1";
  for (int s = 2; s <= 2501; ++s) seeds += ", " + std::to_string(s);
  WriteText(d / "p.yaml", "scenario: bowl\nplacements: [0, 1, 2, 3]\n" + seeds + "]\n");
  const std::string e = ErrorOf(d / "p.yaml");
  EXPECT_NE(e.find("10004 trials in one plan; at most 10000"), std::string::npos) << e;
}

TEST(Plan, IncludeCycleMissingFileAndMixedKindsAreRejected) {
  TempDir d;
  WriteText(d / "a.yaml", "include: [b.yaml]\n");
  WriteText(d / "b.yaml", "include: [a.yaml]\n");
  EXPECT_NE(ErrorOf(d / "a.yaml").find("include cycle"), std::string::npos);
  WriteText(d / "m.yaml", "include: [nope.yaml]\n");
  EXPECT_NE(ErrorOf(d / "m.yaml").find("does not exist"), std::string::npos);
  WriteText(d / "mix.yaml", "include: [m.yaml]\nscenario: bowl\n");
  EXPECT_NE(ErrorOf(d / "mix.yaml").find("'scenario'"), std::string::npos);
  WriteText(d / "half.yaml", "scenario: bowl\nplacements: [0]\n");
  EXPECT_NE(ErrorOf(d / "half.yaml").find("placements and seeds go together"), std::string::npos);
  WriteText(d / "none.yaml", "scenario: bowl\n");
  EXPECT_NE(ErrorOf(d / "none.yaml").find("no trials"), std::string::npos);
}

TEST(Plan, AnIncludingPlansNameIsRejected) {
  // It would be ignored: the trials keep the included plans' names.
  TempDir d;
  WriteText(d / "leaf.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\n");
  WriteText(d / "top.yaml", "include: [leaf.yaml]\nname: top\n");
  std::string e = ErrorOf(d / "top.yaml");
  EXPECT_NE(e.find(d / "top.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find(":2: key 'name'"), std::string::npos) << e;
  EXPECT_NE(e.find("no name of its own"), std::string::npos) << e;
  WriteText(d / "top.yaml", "include: [leaf.yaml]\n");
  EXPECT_EQ(LoadPlanFile(d / "top.yaml")[0].trials[0].trial_id, "leaf-p0-s1");
}

TEST(Plan, BadBleedingIsRejectedAtLoadNamingFileAndKey) {
  TempDir d;
  WriteText(d / "leaf.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\n");
  const std::string bleeding = "include: [leaf.yaml]\ntrial:\n  world:\n    bleeding:\n"
                               "      enabled: true\n";
  WriteText(d / "zero.yaml", bleeding + "      direction: [0, 0, 0]\n");
  std::string e = ErrorOf(d / "zero.yaml");
  EXPECT_NE(e.find(d / "zero.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'trial.world.bleeding'"), std::string::npos) << e;
  EXPECT_NE(e.find("direction is zero"), std::string::npos) << e;
  WriteText(d / "stop.yaml", bleeding + "      start_s: 3\n      stop_s: 2\n");
  e = ErrorOf(d / "stop.yaml");
  EXPECT_NE(e.find("'trial.world.bleeding'"), std::string::npos) << e;
  EXPECT_NE(e.find("stop_s (2.000000) is before start_s (3.000000)"), std::string::npos) << e;
  WriteText(d / "rate.yaml", bleeding + "      rate_mL_per_s: -1\n");
  EXPECT_NE(ErrorOf(d / "rate.yaml").find("'trial.world.bleeding.rate_mL_per_s'"),
            std::string::npos);
  // Off, the settings are not used, and not checked.
  WriteText(d / "off.yaml", "include: [leaf.yaml]\ntrial:\n  world:\n    bleeding:\n"
                            "      direction: [0, 0, 0]\n");
  EXPECT_EQ(ErrorOf(d / "off.yaml"), "");
}

TEST(Plan, BadPhantomMountIsRejectedAtLoadNamingFileAndKey) {
  TempDir d;
  WriteText(d / "leaf.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\n");
  const std::string world = "include: [leaf.yaml]\ntrial:\n  world:\n";
  WriteText(d / "vice.yaml", world + "    phantom: {mount: vice}\n");
  std::string e = ErrorOf(d / "vice.yaml");
  EXPECT_NE(e.find("'trial.world.phantom.mount'"), std::string::npos) << e;
  EXPECT_NE(e.find("clamped"), std::string::npos) << e;
  WriteText(d / "stiff.yaml", world + "    phantom: {mount_stiffness_N_per_m: 1.0e9}\n");
  EXPECT_NE(ErrorOf(d / "stiff.yaml").find("'trial.world.phantom.mount_stiffness_N_per_m'"), std::string::npos);
  // A table has no anchor for the scripted motion to drive.
  WriteText(d / "table.yaml", world + "    phantom: {mount: table}\n    phantom_motion: {amplitude_mm: [1, 0, 0]}\n");
  e = ErrorOf(d / "table.yaml");
  EXPECT_NE(e.find("phantom_motion.amplitude_mm"), std::string::npos) << e;
  WriteText(d / "ok.yaml", world + "    phantom: {mount: table, density_kg_per_m3: 1200}\n");
  EXPECT_EQ(ErrorOf(d / "ok.yaml"), "");
}

TEST(Plan, KeysThatATrialOverwritesAreRefusedNamingWhatControlsThem) {
  TempDir d;
  WriteText(d / "spacing.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\ntrial:\n"
                                "  world:\n    fluid:\n      particle_spacing_m: 0.001\n");
  std::string e = ErrorOf(d / "spacing.yaml");
  EXPECT_NE(e.find(d / "spacing.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("fluid.particle_spacing_m (0.001)"), std::string::npos) << e;
  EXPECT_NE(e.find("resolution"), std::string::npos) << e;
  EXPECT_NE(e.find("particle_spacing_mm"), std::string::npos) << e;
  WriteText(d / "seed.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\ntrial:\n"
                             "  world:\n    render:\n      sensor:\n        seed: 7\n");
  e = ErrorOf(d / "seed.yaml");
  EXPECT_NE(e.find("world.render.sensor.seed (7)"), std::string::npos) << e;
  EXPECT_NE(e.find("seeds: or trials:"), std::string::npos) << e;
}

TEST(Plan, TheSamePlanTwiceInOneRunIsRejected) {
  EXPECT_THROW(LoadPlans({Plan("bowl.yaml"), Plan("table2.yaml")}), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::experiments
