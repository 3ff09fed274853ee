// Tables from records: statistics against hand-computed values, CSV layout.
#include "experiments/results.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/experiments/fake_trial.h"
#include "tests/experiments/test_support.h"

namespace ctcr::experiments {
namespace {

// Hand arithmetic, printed to 1e-12; doubles agree far closer.
constexpr double kTol = 1e-12;

StoredRecord Rec(const std::string& scenario, int placement, const std::string& status,
                 double removed, double time_s) {
  StoredRecord s;
  s.record.spec = {scenario, scenario, placement, 1, scenario + "-p" + std::to_string(placement)};
  s.record.status = status;
  s.record.removed_percent = removed;
  s.record.execution_time_s = time_s;
  s.record.liquid_particles = 100 * (placement + 1);
  return s;
}

TEST(Results, StatIsMeanAndSampleStd) {
  Stat s = ComputeStat({1, 2, 3, 4});
  EXPECT_EQ(s.n, 4);
  EXPECT_NEAR(s.mean, 2.5, kTol);
  EXPECT_NEAR(s.std, std::sqrt(5.0 / 3.0), kTol);  // sum of squares 5, n-1 = 3
  EXPECT_EQ(ComputeStat({7}).std, 0.0);
  EXPECT_EQ(ComputeStat({std::nan(""), 2.0}).n, 1) << "NaN (not measured) is left out";
}

TEST(Results, SummaryLeavesFailedTrialsOutOfTheStatisticsButCountsThem) {
  std::vector<StoredRecord> v = {Rec("bowl", 0, "finished", 99.0, 20.0),
                                 Rec("bowl", 1, "timeout", 90.0, 120.0),
                                 Rec("bowl", 2, "failed", 0.0, 0.0),
                                 Rec("terrain_flat", 0, "finished", 98.0, 50.0)};
  auto s = Summarize(v);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].scenario, "bowl");
  EXPECT_EQ(s[0].trials, 3);
  EXPECT_EQ(s[0].finished, 1);
  EXPECT_EQ(s[0].timeouts, 1);
  EXPECT_EQ(s[0].failed, 1);
  EXPECT_EQ(s[0].removed_percent.n, 2);
  EXPECT_NEAR(s[0].removed_percent.mean, 94.5, kTol);
  EXPECT_NEAR(s[0].execution_time_s.mean, 70.0, kTol);
  EXPECT_NEAR(s[0].liquid_particles.mean, 150.0, kTol);
  // Paper order: Bowl, Two Spheres, Terrain Curved, Terrain Flat.
  EXPECT_EQ(s[1].scenario, "terrain_flat");

  auto j = nlohmann::json::parse(SummaryJson(v));
  EXPECT_EQ(j["scenarios"][0]["removed_percent"]["mean"].get<double>(), 94.5);
  EXPECT_EQ(j["paper"]["rows"][0]["liquid_particles"]["mean"].get<double>(), 46166);
}

TEST(Results, TrialsCsvHasTheIssueColumnsAndQuotesReasons) {
  StoredRecord r = Rec("bowl", 0, "failed", 0, 0);
  r.record.reason = "bad, \"very\"";
  r.record.max_penetration_m = 0.00125;
  r.record.collisions.resize(2);
  std::string csv = TrialsCsv({r});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "trial_id,plan,scenario,placement,seed,liquid_particles,liquid_mL,removed_percent,"
            "execution_time_s,world_steps,actions,homing_count,ik_table_fallbacks,collision_events,"
            "max_penetration_mm,max_contact_force_N,load_cell_removed_g,controller_rate_hz,status,reason");
  // A record from before contact forces and the load cell leaves their columns empty.
  EXPECT_NE(csv.find(",2,1.25,,,0,failed,\"bad, \"\"very\"\"\"\n"), std::string::npos) << csv;
  r.record.max_contact_force_N = 0.75;  // N, with contact forces
  r.record.load_cell_removed_g = 1.375;
  csv = TrialsCsv({r});
  EXPECT_NE(csv.find(",2,1.25,0.75,1.375,0,failed,"), std::string::npos) << csv;
}

TEST(Results, CollisionsCsvGivesDurationAndDepthInMm) {
  StoredRecord r = Rec("bowl", 0, "finished", 99, 20);
  r.record.collisions.push_back({1.5, 2.0, 0.0003, "outer", "homing", 0.504, std::nullopt, std::nullopt});
  r.record.collisions.push_back({3.0, 3.0, 0.0001, "inner", "homing", 0.004, std::nullopt, std::nullopt});  // one step
  r.record.collisions.push_back({4.0, 4.5, 0.0002, "inner", "homing", std::nullopt, std::nullopt, std::nullopt});  // no duration: end - start
  r.record.collisions[0].peak_force_N = 0.25;
  r.record.collisions[0].impulse_N_s = 0.0625;
  std::string csv = CollisionsCsv({r});
  EXPECT_NE(csv.find("bowl-p0,bowl,1.5,2,0.504,0.3,outer,homing,0.25,0.0625\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("bowl-p0,bowl,3,3,0.004,0.1,inner,homing,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("bowl-p0,bowl,4,4.5,0.5,0.2,inner,homing,,\n"), std::string::npos) << csv;
}

TEST(Results, TimelineCsvSpeaksMmAndPercent) {
  TrialRecord r;
  TimelineSample s;
  s.t_s = 0.2;
  s.state = "Move to Liquid";
  s.removed_fraction = 0.5;
  s.p_W_tip_m[0] = 0.001;
  s.p_W_tip_m[2] = -0.002;
  s.min_clearance_m = 0.0015;
  s.decision = "moving to the liquid, 2.1 mm to the approach point";  // a comma: quoted
  s.liquid_px = 1234;
  s.liquid_px_around_tip = 56;
  s.step = 50;  // of 4 ms
  r.timeline.push_back(s);
  s.liquid_px = s.liquid_px_around_tip = -1;  // a record from before the counts
  s.step = -1;
  s.decision = "";
  s.contact_force_N = 0.125;
  r.timeline.push_back(s);
  EXPECT_EQ(TimelineCsv(r),
            "t_s,state,removed_percent,tip_x_mm,tip_y_mm,tip_z_mm,min_clearance_mm,liquid_px,"
            "liquid_px_around_tip,decision,contact_force_N,step\n"
            "0.2,Move to Liquid,50,1,0,-2,1.5,1234,56,\"moving to the liquid, 2.1 mm to the approach "
            "point\",,50\n"
            "0.2,Move to Liquid,50,1,0,-2,1.5,,,,0.125,\n");
}

// The CSV headers are documented in one place, experiments/schemas/csv_columns.md: the
// line under each file's heading is the header the code writes.
std::string DocumentedHeader(const std::string& heading) {
  std::ifstream in(testing::SourceDir() + "/experiments/schemas/csv_columns.md");
  bool in_section = false, in_block = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## " + heading;
    else if (in_section && line == "```") in_block = !in_block;
    else if (in_section && in_block) return line;
  }
  return "no header under '## " + heading + "'";
}

std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

TEST(Results, CsvHeadersAreTheDocumentedOnes) {
  EXPECT_EQ(FirstLine(TrialsCsv({})), DocumentedHeader("trials.csv"));
  EXPECT_EQ(FirstLine(CollisionsCsv({})), DocumentedHeader("collisions.csv"));
  EXPECT_EQ(FirstLine(TimelineCsv(TrialRecord{})), DocumentedHeader("trials/\\<id\\>.timeline.csv"));
}

}  // namespace
}  // namespace ctcr::experiments
