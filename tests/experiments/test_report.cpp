// The report: Table II beside the paper's numbers, collision analysis.
#include "experiments/report.h"

#include <gtest/gtest.h>

#include "experiments/results.h"

namespace ctcr::experiments {
namespace {

StoredRecord Rec(const std::string& scenario, int placement, double removed, double time_s) {
  StoredRecord s;
  s.record.spec = {scenario, scenario, placement, 1, scenario + "-p" + std::to_string(placement)};
  s.record.status = "finished";
  s.record.removed_percent = removed;
  s.record.execution_time_s = time_s;
  s.record.liquid_particles = 40000;
  s.record.controller_rate_hz = 5.0;
  return s;
}

TEST(Report, Table2ShowsOursBesideThePapers) {
  std::string t = FormatTable2({Rec("bowl", 0, 99.0, 20.0), Rec("bowl", 1, 98.0, 30.0)});
  EXPECT_NE(t.find("Bowl"), std::string::npos) << t;
  EXPECT_NE(t.find("46166 +- 4698"), std::string::npos) << "paper particles: " << t;
  EXPECT_NE(t.find("99.84"), std::string::npos) << "paper removed %: " << t;
  EXPECT_NE(t.find("27.7 +- 6.8"), std::string::npos) << "paper time: " << t;
  EXPECT_NE(t.find("98.50"), std::string::npos) << "our mean removed %: " << t;
  EXPECT_NE(t.find("25.0 +- 7.1"), std::string::npos) << "our time, sample std: " << t;
  EXPECT_NE(t.find("2/2"), std::string::npos) << t;
  EXPECT_EQ(t.find("Two Spheres"), std::string::npos) << "no row without records";
}

TEST(Report, WarningsAreSummedOverTheTrialsThatCountThem) {
  StoredRecord a = Rec("bowl", 0, 99.0, 20.0), b = Rec("bowl", 1, 98.0, 30.0);
  StoredRecord old = Rec("bowl", 2, 97.0, 30.0);  // written before the counts
  EXPECT_EQ(FormatTable2({a, old}).find("Warnings"), std::string::npos)
      << "no line without counts";
  a.record.warnings = TrialWarnings{.world_fk_failures = 2, .fluid_unconverged_solves = 5,
                                    .controller_fk_failures = 0, .ik_failures = 1};
  b.record.warnings = TrialWarnings{};  // a clean trial
  const std::string t = FormatTable2({a, b, old});
  EXPECT_NE(t.find("Warnings: 1 of 2 trials ran through numerical trouble; summed: world FK "
                   "unconverged 2 steps, fluid solves unconverged 5, controller FK unconverged "
                   "0 cycles, IK unconverged 1 solves"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("(1 records, written before these counts, are left out)"), std::string::npos)
      << t;
}

TEST(Report, ComputeSectionSumsTheTrialsWallTimes) {
  StoredRecord a = Rec("bowl", 0, 99.0, 20.0), b = Rec("bowl", 1, 98.0, 30.0);
  StoredRecord c = Rec("two_spheres", 0, 99.0, 20.0);
  a.wall_s = 100.0;
  b.wall_s = 200.0;
  c.wall_s = 50.0;
  // The particle-steps are summed over every state of every trial; a trial without the
  // count (c: no state_work at all) leaves its scenario's and the total's cell "-".
  a.record.state_work["homing"] = {.fluid_particle_substeps = 1'000'000};
  a.record.state_work["suction_liquid"] = {.fluid_particle_substeps = 20'000'000};
  b.record.state_work["suction_liquid"] = {.fluid_particle_substeps = 30'500'000};
  const std::string t = FormatTable2({a, b, c});
  EXPECT_NE(t.find("Bowl            2       150.0 +- 70.7       300.0       51.5\n"),
            std::string::npos) << t;
  EXPECT_NE(t.find("Two Spheres     1       50.0 +- 0.0         50.0        -\n"),
            std::string::npos) << t;
  EXPECT_NE(t.find("all             3                           350.0       -  "),
            std::string::npos) << t;
  c.record.state_work["homing"] = {.fluid_particle_substeps = 2'000'000};
  EXPECT_NE(FormatTable2({a, b, c}).find("350.0       53.5  "), std::string::npos);
}

TEST(Report, WorldStepsPerStateGiveMeanSubStepAndWallPerSimulatedSecond) {
  StoredRecord a = Rec("bowl", 0, 99.0, 20.0), b = Rec("bowl", 1, 98.0, 30.0);
  a.record.state_durations_s["suction_liquid"] = 2.0;
  a.record.state_work["suction_liquid"] = {.fluid_substeps = 2500,
                                           .fluid_particle_substeps = 20'000'000,
                                           .solver_iterations = 20000,
                                           .world_step_wall_s = 10.0};
  b.record.state_durations_s["suction_liquid"] = 3.0;
  b.record.state_work["suction_liquid"] = {.fluid_substeps = 2500,
                                           .fluid_particle_substeps = 30'000'000,
                                           .solver_iterations = 15000,
                                           .world_step_wall_s = 15.0};
  b.record.state_durations_s["homing"] = 1.0;
  // A record written before the particle count: its column reads "-".
  b.record.state_work["homing"] = {.fluid_substeps = 1000,
                                   .fluid_particle_substeps = std::nullopt,
                                   .solver_iterations = 5000,
                                   .world_step_wall_s = 2.0};
  const std::string t = FormatTable2({a, b});
  // suction: 5 s over 5000 sub-steps = 1 ms, 35000 / 5000 = 7 iterations, 25 s / 5 s,
  // 25 s / 5e7 particle-steps = 0.5 us.
  EXPECT_NE(t.find("suction_liquid  5.0           1.000             7.00                     "
                   "5.00                               0.500"),
            std::string::npos) << t;
  EXPECT_NE(t.find("homing          1.0           1.000             5.00                     "
                   "2.00                               -"),
            std::string::npos) << t;
  EXPECT_EQ(FormatTable2({Rec("bowl", 0, 99.0, 20.0)}).find("World steps per controller state"),
            std::string::npos) << "no section for records without the counts";
}

TEST(Report, TheMeanSubStepLeavesOutTheTimeTheFluidSlept) {
  StoredRecord a = Rec("bowl", 0, 99.0, 20.0);
  a.record.state_durations_s["homing"] = 4.0;
  a.record.state_work["homing"] = {.fluid_substeps = 1000,
                                   .fluid_particle_substeps = 1'000'000,
                                   .solver_iterations = 3000,
                                   .fluid_asleep_s = 3.0,
                                   .world_step_wall_s = 1.0};
  const std::string t = FormatTable2({a});
  // 4 s simulated, 3 s of it asleep: 1 s over 1000 sub-steps = 1 ms; 1 s / 4 s of wall.
  EXPECT_NE(t.find("homing          4.0           1.000             3.00                     "
                   "0.25                               1.000"),
            std::string::npos) << t;
  EXPECT_NE(t.find("the fluid was asleep (held still, no sub-steps) for homing 75% of the "
                   "simulated time"),
            std::string::npos) << t;
  EXPECT_EQ(FormatTable2({Rec("bowl", 0, 99.0, 20.0)}).find("asleep"), std::string::npos);
}

TEST(Report, WallPerParticleStepLeavesOutRecordsWithoutTheCount) {
  // An old record's wall has no particle-steps beside it: dividing the summed wall by the
  // new records' count alone would overstate the cost.
  StoredRecord a = Rec("bowl", 0, 99.0, 20.0), b = Rec("bowl", 1, 98.0, 30.0);
  a.record.state_durations_s["suction_liquid"] = 2.0;
  a.record.state_work["suction_liquid"] = {.fluid_substeps = 2000,
                                           .fluid_particle_substeps = 20'000'000,
                                           .solver_iterations = 20000,
                                           .world_step_wall_s = 10.0};
  b.record.state_durations_s["suction_liquid"] = 2.0;
  b.record.state_work["suction_liquid"] = {.fluid_substeps = 2000,
                                           .fluid_particle_substeps = std::nullopt,
                                           .solver_iterations = 20000,
                                           .world_step_wall_s = 30.0};
  const std::string t = FormatTable2({a, b});
  // 40 s / 4 s = 10.00 wall s per simulated s from both; 10 s / 2e7 = 0.500 us from a alone.
  EXPECT_NE(t.find("suction_liquid  4.0           1.000             10.00                    "
                   "10.00                              0.500"),
            std::string::npos) << t;
  EXPECT_NE(t.find("1 of 2 records, written before the count, are left out"), std::string::npos)
      << t;
  EXPECT_EQ(FormatTable2({a}).find("left out"), std::string::npos) << "no note when all count";
  const std::string t3 = FormatTable2({a, Rec("bowl", 2, 97.0, 25.0)});
  EXPECT_NE(t3.find("(1 of 2 records, written before these counts, are left out)"),
            std::string::npos) << t3;
}

TEST(Report, CollisionAnalysisAggregatesPerScenarioStateAndTube) {
  StoredRecord a = Rec("bowl", 0, 99, 20);
  // Durations count the steps in contact: one 4 ms step more than end - start.
  a.record.collisions = {{1.0, 1.5, 0.0002, "outer", "Homing", 0.504},
                         {3.0, 3.25, 0.0007, "middle", "Suction Liquid", 0.254},
                         {4.0, 4.5, 0.0001, "outer", "Homing", 0.504}};
  for (int i = 0; i < 20; ++i) {
    TimelineSample s;
    s.min_clearance_m = (i - 2) * 0.0005;  // -1.0 .. 8.5 mm in 0.5 mm steps
    a.record.timeline.push_back(s);
  }
  std::string t = FormatCollisionAnalysis({a});
  // Homing: 2 events, 1.008 s in contact, worst 0.2 mm.
  EXPECT_NE(t.find("Homing            2       1.008      0.200"), std::string::npos) << t;
  EXPECT_NE(t.find("outer             2       1.008      0.200"), std::string::npos) << t;
  EXPECT_NE(t.find("Bowl              3       1.262      0.700"), std::string::npos) << t;
  // 2 of 20 samples penetrate (-1.0, -0.5 mm); one each in [0, 0.5) and [0.5, 1).
  // Linear-interpolated quantiles: p5 = -0.525, p50 = 3.75, p95 = 8.025 mm.
  EXPECT_NE(t.find("Bowl              20       -1.00    -0.52    3.75     8.03     0.100    "
                   "0.050    0.050    0.100    0.300    0.400"),
            std::string::npos)
      << t;
}

// Peak contact forces per group as the episodes' p50, p95 and max, with the
// summed impulse; groups whose records have no forces show dashes.
TEST(Report, CollisionAnalysisGivesForcePercentiles) {
  StoredRecord a = Rec("bowl", 0, 99, 20);
  a.record.collisions = {{1.0, 1.5, 0.0, "inner", "Suction Liquid", 0.504, 0.1, 0.01},
                         {2.0, 2.5, 0.0, "inner", "Suction Liquid", 0.504, 0.3, 0.02},
                         {3.0, 3.5, 0.0, "inner", "Suction Liquid", 0.504, 0.5, 0.04},
                         {4.0, 4.5, 0.0001, "outer", "Homing", 0.504}};
  std::string t = FormatCollisionAnalysis({a});
  // Linear-interpolated over 0.1, 0.3, 0.5 N: p50 0.3, p95 0.48, max 0.5; impulse 0.07 N s.
  EXPECT_NE(t.find("Suction Liquid    3       1.512      0.000           0.300       0.480    0.500    0.0700"),
            std::string::npos) << t;
  EXPECT_NE(t.find("Homing            1       0.504      0.100           -           -        -        -"),
            std::string::npos) << t;
}

}  // namespace
}  // namespace ctcr::experiments
