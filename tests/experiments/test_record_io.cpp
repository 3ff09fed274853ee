// Records on disk: exact round trip, atomic writes, tolerant loading.
#include "experiments/record_io.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include <nlohmann/json.hpp>

#include "tests/experiments/fake_trial.h"
#include "tests/experiments/test_support.h"

namespace ctcr::experiments {
namespace {

// One default config, not a TrialConfig{} temporary per use: GCC 12 warned that the
// temporaries' defaulted strings may be used uninitialized (a false positive).
const TrialConfig& Defaults() {
  static const TrialConfig c;
  return c;
}

using testing::TempDir;
using testing::WriteText;

TrialRecord Sample() {
  TrialSpec spec{"bowl", "bowl", 2, 123456789012345ull, "bowl-p2-s123456789012345"};
  TrialRecord r = testing::FakeTrial(Defaults(), spec, nullptr);
  r.reason = "quote \" and, comma\nnewline";
  r.timeline.back().min_clearance_m = std::nan("");  // no clearance measured
  r.timeline.back().decision = "re-planned (liquid moved 2.0 mm); moving, \"quoted\"";
  r.timeline.back().liquid_px = 4321;
  r.timeline.back().liquid_px_around_tip = 0;
  return r;
}

TEST(RecordIo, RoundTripIsExactIncludingNaN) {
  TrialRecord r = Sample();
  std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  StoredRecord back = RecordFromJson(text, "mem");
  EXPECT_EQ(RecordToJson(back.record, back.config_json, back.wall_s), text)
      << "write -> read -> write must reproduce the file byte for byte";
  EXPECT_EQ(back.record.spec.seed, 123456789012345ull);
  EXPECT_EQ(back.record.timeline.size(), r.timeline.size());
  EXPECT_EQ(back.record.timeline[3].removed_fraction, r.timeline[3].removed_fraction);
  EXPECT_TRUE(std::isnan(back.record.timeline.back().min_clearance_m));
  EXPECT_EQ(back.record.reason, r.reason);
  EXPECT_EQ(back.record.timeline.back().decision, r.timeline.back().decision);
  EXPECT_EQ(back.record.timeline.back().liquid_px, 4321);
  EXPECT_EQ(back.record.timeline.back().liquid_px_around_tip, 0);
  EXPECT_EQ(back.record.timeline.front().liquid_px, -1);  // the fake trial records none
  EXPECT_EQ(back.wall_s, 1.25);
  ASSERT_EQ(back.record.state_work.size(), r.state_work.size());
  EXPECT_EQ(back.record.state_work.at("suction_liquid").fluid_substeps,
            r.state_work.at("suction_liquid").fluid_substeps);
  EXPECT_EQ(back.record.state_work.at("suction_liquid").fluid_particle_substeps,
            r.state_work.at("suction_liquid").fluid_particle_substeps);
  // Simulated time as step counts (issue 40): the trial's, each sample's, each state's.
  ASSERT_TRUE(r.world_steps.has_value());
  EXPECT_EQ(back.record.world_steps, r.world_steps);
  EXPECT_EQ(back.record.world_dt_s, 0.004);
  EXPECT_EQ(back.record.timeline[3].step, r.timeline[3].step);
  EXPECT_EQ(back.record.state_work.at("homing").world_steps,
            r.state_work.at("homing").world_steps);
}

// Records from before the step counts load with them empty (-1 in a sample) and are
// written back without them.
TEST(RecordIo, RecordsWithoutStepCountsStillLoad) {
  nlohmann::json j = nlohmann::json::parse(RecordToJson(Sample(), ConfigToJson(Defaults()), 1.25));
  j.erase("world_steps");
  j.erase("world_dt_s");
  for (auto& s : j.at("timeline")) s.erase("step");
  for (auto& [state, work] : j.at("state_work").items()) work.erase("world_steps");
  const StoredRecord old = RecordFromJson(j.dump(1), "old.json");
  EXPECT_FALSE(old.record.world_steps.has_value());
  EXPECT_EQ(old.record.timeline.front().step, -1);
  EXPECT_FALSE(old.record.state_work.at("homing").world_steps.has_value());
  EXPECT_EQ(RecordToJson(old.record, old.config_json, old.wall_s), j.dump(1) + "\n");
}

TEST(RecordIo, StateWorkWithoutParticleStepsStillLoads) {
  // Records written before the particle count: the other counts load, it reads empty.
  TrialRecord r = Sample();
  nlohmann::json j = nlohmann::json::parse(RecordToJson(r, ConfigToJson(Defaults()), 1.25));
  for (auto& [state, work] : j.at("state_work").items()) work.erase("fluid_particle_substeps");
  StoredRecord back = RecordFromJson(j.dump(1), "old.json");
  ASSERT_EQ(back.record.state_work.size(), r.state_work.size());
  EXPECT_FALSE(back.record.state_work.at("suction_liquid").fluid_particle_substeps.has_value());
  // Written back, it stays absent rather than becoming a count of 0.
  EXPECT_FALSE(nlohmann::json::parse(RecordToJson(back.record, ConfigToJson(Defaults()), 1.25))
                   .at("state_work")
                   .at("suction_liquid")
                   .contains("fluid_particle_substeps"));
  EXPECT_EQ(back.record.state_work.at("suction_liquid").solver_iterations,
            r.state_work.at("suction_liquid").solver_iterations);
}

TEST(RecordIo, FluidAsleepTimeRoundTripsAndIsWrittenOnlyWhereTheFluidSlept) {
  TrialRecord r = Sample();
  r.state_work["homing"].fluid_asleep_s = 1.236;
  const nlohmann::json j = nlohmann::json::parse(RecordToJson(r, ConfigToJson(Defaults()), 1.25));
  EXPECT_EQ(j.at("state_work").at("homing").at("fluid_asleep_s").get<double>(), 1.236);
  // Where it never slept (every record of a plan without sleep) the key is absent.
  EXPECT_FALSE(j.at("state_work").at("suction_liquid").contains("fluid_asleep_s"));
  const StoredRecord back = RecordFromJson(j.dump(1), "r.json");
  EXPECT_EQ(back.record.state_work.at("homing").fluid_asleep_s, 1.236);
  EXPECT_EQ(back.record.state_work.at("suction_liquid").fluid_asleep_s, 0.0);
}

TEST(RecordIo, WarningsRoundTripAndRecordsWithoutThemStillLoad) {
  TrialRecord r = Sample();
  r.warnings = TrialWarnings{.world_fk_failures = 3, .fluid_unconverged_solves = 7,
                             .controller_fk_failures = 1, .ik_failures = 2};
  const std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  StoredRecord back = RecordFromJson(text, "mem");
  ASSERT_TRUE(back.record.warnings.has_value());
  EXPECT_EQ(back.record.warnings->world_fk_failures, 3);
  EXPECT_EQ(back.record.warnings->fluid_unconverged_solves, 7);
  EXPECT_EQ(back.record.warnings->controller_fk_failures, 1);
  EXPECT_EQ(back.record.warnings->ik_failures, 2);
  EXPECT_EQ(RecordToJson(back.record, back.config_json, back.wall_s), text);
  nlohmann::json j = nlohmann::json::parse(text);
  j.erase("warnings");  // a record written before them
  EXPECT_FALSE(RecordFromJson(j.dump(1), "old.json").record.warnings.has_value());
}

TEST(RecordIo, LoadCellSinkAndSpilledMassesRoundTripAndOldRecordsLeaveThemEmpty) {
  TrialRecord r = Sample();
  r.load_cell_removed_g = 1.4871;
  r.sink_removed_g = 1.4932;
  r.spilled_mL = 0.002;
  const std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  const StoredRecord back = RecordFromJson(text, "mem");
  EXPECT_EQ(back.record.load_cell_removed_g, 1.4871);
  EXPECT_EQ(back.record.sink_removed_g, 1.4932);
  EXPECT_EQ(back.record.spilled_mL, 0.002);
  EXPECT_EQ(RecordToJson(back.record, back.config_json, back.wall_s), text);
  nlohmann::json j = nlohmann::json::parse(text);
  j.erase("load_cell_removed_g");  // a record written before the load cell
  j.erase("sink_removed_g");
  j.erase("spilled_mL");
  const StoredRecord old = RecordFromJson(j.dump(1), "old.json");
  EXPECT_FALSE(old.record.load_cell_removed_g.has_value());
  EXPECT_FALSE(old.record.sink_removed_g.has_value());
  EXPECT_FALSE(old.record.spilled_mL.has_value());
}

// A contact's duration counts its steps (a one-step touch lasts dt); records written
// before the field get it from their world step and the step times.
TEST(RecordIo, ContactDurationsRoundTripAndOldRecordsGetThemFromTheWorldStep) {
  TrialRecord r = Sample();
  r.collisions = {{1.000, 1.000, 2e-4, "inner", "homing", 0.004, std::nullopt, std::nullopt},
                  {2.000, 2.012, 3e-4, "outer", "suction_liquid", 0.016, std::nullopt, std::nullopt}};
  const std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  StoredRecord back = RecordFromJson(text, "mem");
  ASSERT_EQ(back.record.collisions.size(), 2u);
  EXPECT_EQ(back.record.collisions[0].duration_s, 0.004);
  EXPECT_EQ(back.record.collisions[1].duration_s, 0.016);
  nlohmann::json j = nlohmann::json::parse(text);
  for (auto& c : j.at("collisions")) c.erase("duration_s");
  ASSERT_EQ(Defaults().world.dt_s, 0.004);  // the steps below are of 4 ms
  StoredRecord old = RecordFromJson(j.dump(1), "old.json");
  EXPECT_EQ(old.record.collisions[0].duration_s, 1 * 0.004);
  EXPECT_EQ(old.record.collisions[1].duration_s, 4 * 0.004);
  j["config"] = nlohmann::json::object();  // no world step known: end - start
  EXPECT_EQ(ContactSeconds(RecordFromJson(j.dump(1), "bare.json").record.collisions[1]),
            2.012 - 2.000);
}

// Contact forces round-trip; records from before them load without.
TEST(RecordIo, ContactForcesRoundTripAndOldRecordsLoadWithout) {
  TrialRecord r = Sample();
  r.collisions = {{1.000, 1.000, 2e-4, "inner", "homing", 0.004, 0.375, 0.0015}};
  r.max_contact_force_N = 0.375;
  r.actuator_stalls = 12;
  r.timeline.back().contact_force_N = 0.25;
  const std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  StoredRecord back = RecordFromJson(text, "mem");
  EXPECT_EQ(RecordToJson(back.record, back.config_json, back.wall_s), text);
  EXPECT_EQ(back.record.collisions[0].peak_force_N, 0.375);
  EXPECT_EQ(back.record.collisions[0].impulse_N_s, 0.0015);
  EXPECT_EQ(back.record.max_contact_force_N, 0.375);
  EXPECT_EQ(back.record.actuator_stalls, 12);
  EXPECT_EQ(back.record.timeline.back().contact_force_N, 0.25);
  EXPECT_EQ(back.record.timeline.front().contact_force_N, -1.0);  // the fake trial records none
  nlohmann::json j = nlohmann::json::parse(text);
  for (auto& c : j.at("collisions")) c.erase("peak_force_N"), c.erase("impulse_N_s");
  j.erase("max_contact_force_N");
  j.erase("actuator_stalls");
  const StoredRecord old = RecordFromJson(j.dump(1), "old.json");
  EXPECT_FALSE(old.record.collisions[0].peak_force_N);
  EXPECT_FALSE(old.record.max_contact_force_N);
  EXPECT_FALSE(old.record.actuator_stalls);
}

// The faults a trial ran through (trial: faults:) are written only where some were on,
// so a record of a plan without them is the one it was before.
TEST(RecordIo, FaultCountsRoundTripAndAreWrittenOnlyWhereFaultsWereOn) {
  TrialRecord r = Sample();
  EXPECT_FALSE(nlohmann::json::parse(RecordToJson(r, ConfigToJson(Defaults()), 1.25))
                   .contains("faults"));  // the record's own key (its config has one too)
  r.faults = {{"dropped_frames", 63}, {"late_frames", 56}};
  const std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  const StoredRecord back = RecordFromJson(text, "mem");
  EXPECT_EQ(back.record.faults, r.faults);
  EXPECT_EQ(RecordToJson(back.record, back.config_json, back.wall_s), text);
}

TEST(RecordIo, RecordsWithoutStateWorkStillLoad) {
  // Records written before the per-state work existed.
  TrialRecord r = Sample();
  nlohmann::json j = nlohmann::json::parse(RecordToJson(r, ConfigToJson(Defaults()), 1.25));
  j.erase("state_work");
  StoredRecord back = RecordFromJson(j.dump(1), "old.json");
  EXPECT_TRUE(back.record.state_work.empty());
  EXPECT_EQ(back.record.actions, r.actions);
}

TEST(RecordIo, RecordsWithoutDecisionsOrPixelCountsStillLoad) {
  // Timelines written before the decision and pixel-count columns existed.
  TrialRecord r = Sample();
  nlohmann::json j = nlohmann::json::parse(RecordToJson(r, ConfigToJson(Defaults()), 1.25));
  for (auto& sample : j.at("timeline")) {
    sample.erase("decision");
    sample.erase("liquid_px");
    sample.erase("liquid_px_around_tip");
  }
  ASSERT_FALSE(j.at("timeline").back().contains("decision"));
  StoredRecord back = RecordFromJson(j.dump(1), "old.json");
  EXPECT_EQ(back.record.timeline.size(), r.timeline.size());
  EXPECT_EQ(back.record.timeline.back().decision, "");
  EXPECT_EQ(back.record.timeline.back().liquid_px, -1);
  EXPECT_EQ(back.record.timeline.back().liquid_px_around_tip, -1);
}

TEST(RecordIo, ConfigJsonHoldsEveryTrialConfigKey) {
  TrialConfig c;
  c.sim_time_cap_s = 42.5;
  std::string j = ConfigToJson(c);
  EXPECT_NE(j.find("\"sim_time_cap_s\":42.5"), std::string::npos) << j;
  EXPECT_NE(ConfigToJson(Defaults()), j);
}

TEST(RecordIo, NotARecordIsRejectedNamingTheSource) {
  try {
    RecordFromJson("{\"format\": \"x\"}", "trials/a.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trials/a.json"), std::string::npos);
  }
  EXPECT_THROW(RecordFromJson("{\"format\": \"ctcr-suc", "b"), std::invalid_argument);
}

// The reader's integers are exact and in range: nlohmann's get<int>() converted a float
// such as 1e30 with a static_cast (undefined behaviour under UBSan, fuzz_record,
// tests/fuzz/crashes/record-float-*.json) and wrapped a seed of -7 to 2^64 - 7.
TEST(RecordIo, IntegersThatAreFloatsOrOutOfRangeAreRefusedNamingTheKey) {
  const std::string text = RecordToJson(Sample(), ConfigToJson(Defaults()), 1.25);
  const auto error_of = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(text);
    edit(j);
    try {
      RecordFromJson(j.dump(1), "trials/x.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = error_of([](nlohmann::json& j) { j["spec"]["placement"] = 1e30; });
  EXPECT_NE(e.find("trials/x.json"), std::string::npos) << e;
  EXPECT_NE(e.find("key 'placement': expected an integer"), std::string::npos) << e;
  e = error_of([](nlohmann::json& j) { j["spec"]["seed"] = -7; });
  EXPECT_NE(e.find("key 'seed'"), std::string::npos) << e;
  e = error_of([](nlohmann::json& j) { j["actions"] = 2147483648LL; });  // INT_MAX + 1
  EXPECT_NE(e.find("key 'actions'"), std::string::npos) << e;
  e = error_of([](nlohmann::json& j) { j["timeline"][0]["liquid_px"] = 5e20; });
  EXPECT_NE(e.find("key 'liquid_px'"), std::string::npos) << e;
  e = error_of([](nlohmann::json& j) { j["faults"] = {{"dropped_frames", 0.5}}; });
  EXPECT_NE(e.find("key 'faults.dropped_frames'"), std::string::npos) << e;
  // The edges themselves still load.
  EXPECT_EQ(error_of([](nlohmann::json& j) {
              j["spec"]["seed"] = std::numeric_limits<std::uint64_t>::max();
              j["actions"] = 2147483647;
            }),
            "");
}

// A contact span of more steps than an int holds overflowed the step count that old
// records' durations are made from (undefined behaviour); it is now counted in double.
TEST(RecordIo, AContactSpanTooLongForAnIntStillGetsItsDuration) {
  nlohmann::json j = nlohmann::json::parse(RecordToJson(Sample(), ConfigToJson(Defaults()), 1.25));
  j["collisions"] = nlohmann::json::array(
      {{{"t_start_s", 0.0}, {"t_end_s", 1e10}, {"max_depth_m", 1e-4}, {"tube", "inner"},
        {"controller_state", "homing"}},
       {{"t_start_s", 0.0}, {"t_end_s", nullptr}, {"max_depth_m", 1e-4}, {"tube", "inner"},
        {"controller_state", "homing"}}});
  const StoredRecord r = RecordFromJson(j.dump(1), "long.json");
  ASSERT_EQ(r.record.collisions.size(), 2u);
  EXPECT_EQ(r.record.collisions[0].duration_s, (2.5e12 + 1.0) * 0.004);
  EXPECT_FALSE(r.record.collisions[1].duration_s.has_value());  // no end: none made up
}

// What a trial ran on round-trips; records written before it load with both empty and
// write neither back.
TEST(RecordIo, SceneHashAndBuildRoundTripAndOldRecordsLeaveThemEmpty) {
  TrialRecord r = Sample();
  r.scene_hash = "fnv1a64:0123456789abcdef";
  r.build = "git 44543e9; GNU 12.2.0 x86_64 native=OFF";
  const std::string text = RecordToJson(r, ConfigToJson(Defaults()), 1.25);
  const StoredRecord back = RecordFromJson(text, "mem");
  EXPECT_EQ(back.record.scene_hash, r.scene_hash);
  EXPECT_EQ(back.record.build, r.build);
  nlohmann::json j = nlohmann::json::parse(text);
  j.erase("scene_hash");
  j.erase("build");
  const StoredRecord old = RecordFromJson(j.dump(1), "old.json");
  EXPECT_EQ(old.record.scene_hash, "");
  EXPECT_EQ(old.record.build, "");
  const nlohmann::json again =
      nlohmann::json::parse(RecordToJson(old.record, old.config_json, old.wall_s));
  EXPECT_FALSE(again.contains("scene_hash"));
  EXPECT_FALSE(again.contains("build"));
}

TEST(RecordIo, AtomicWriteReplacesAndLeavesNoTempFile) {
  TempDir d;
  std::string p = d / "x/y.json";
  WriteFileAtomic(p, "one");
  WriteFileAtomic(p, "two");
  EXPECT_EQ(ReadFile(p), "two");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(d / "x")) (void)e, ++files;
  EXPECT_EQ(files, 1);
}

// On a shared file system the tasks of an array job write into one folder: temp names
// carry the host as well as the pid, and only a dead writer's temp files are removed.
TEST(RecordIo, TempNamesCarryHostAndPid) {
  char host[256] = "";
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  const std::string name = TempFileName("/d/a.json", 7);
  EXPECT_EQ(name, "/d/a.json.tmp." + std::string(host) + "." + std::to_string(::getpid()) + ".7");
}

TEST(RecordIo, StaleTempFilesGoOtherTasksFreshOnesStay) {
  TempDir d;
  namespace fs = std::filesystem;
  // A pid above any pid_max (2^22) never runs.
  const std::string dead = fs::path(TempFileName(d / "a.json", 0)).filename().string();
  const std::string dead_name =
      dead.substr(0, dead.rfind('.', dead.rfind('.') - 1)) + ".99999999.0";
  const std::string mine = fs::path(TempFileName(d / "b.json", 0)).filename().string();
  WriteText(d / dead_name, "x");                                // this host, a dead writer
  WriteText(d / mine, "x");                                     // this process: running
  WriteText(d / "c.json.tmp.node-7.cluster.1234.0", "x");      // another host, fresh
  WriteText(d / "e.json.tmp.node-8.cluster.1234.0", "x");      // another host, old
  fs::last_write_time(d / "e.json.tmp.node-8.cluster.1234.0",
                      fs::file_time_type::clock::now() -
                          std::chrono::seconds(static_cast<int>(2 * kStaleTempFileAgeS)));
  WriteText(d / "f.json", "x");
  EXPECT_EQ(RemoveStaleTempFiles(d.path()), 2);
  EXPECT_FALSE(fs::exists(d / dead_name));
  EXPECT_TRUE(fs::exists(d / mine));
  EXPECT_TRUE(fs::exists(d / "c.json.tmp.node-7.cluster.1234.0"));
  EXPECT_FALSE(fs::exists(d / "e.json.tmp.node-8.cluster.1234.0"));
  EXPECT_TRUE(fs::exists(d / "f.json"));
  EXPECT_EQ(RemoveStaleTempFiles(d / "missing"), 0);
}

TEST(RecordIo, LoadRecordsSkipsTempAndBrokenFilesAndSortsBySpec) {
  TempDir d;
  TrialRecord a = Sample();
  TrialRecord b = Sample();
  b.spec.placement = 0;
  b.spec.trial_id = "bowl-p0-s1";
  WriteFileAtomic(RecordPath(d.path(), a.spec.trial_id), RecordToJson(a, "{}", 0));
  WriteFileAtomic(RecordPath(d.path(), b.spec.trial_id), RecordToJson(b, "{}", 0));
  WriteText(d / "trials/c.json", "{\"format\": \"ctcr-suction-trial-record/1\", \"spec\"");
  WriteText(d / "trials/d.json.tmp.1.0", "partial");
  std::vector<std::string> bad;
  auto recs = LoadRecords(d.path(), &bad);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].record.spec.trial_id, "bowl-p0-s1");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].find("c.json"), std::string::npos);
}

}  // namespace
}  // namespace ctcr::experiments
