// `ctcr-suction merge`: shard folders into one result folder, and what it refuses.
#include "experiments/merge.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "experiments/cli.h"
#include "experiments/record_io.h"
#include "experiments/results.h"
#include "tests/experiments/fake_trial.h"
#include "tests/experiments/test_support.h"

namespace ctcr::experiments {
namespace {

namespace fs = std::filesystem;
using testing::SourceDir;
using testing::TempDir;

std::string Plan(const std::string& n) { return SourceDir() + "/experiments/" + n; }

// The real CLI with the fake trial; returns its exit status.
int Cli(std::vector<std::string> args, std::string* err_text = nullptr) {
  std::ostringstream out, err;
  args.insert(args.begin(), "ctcr-suction");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  CliHooks hooks;
  hooks.trial = [](const TrialConfig& c, const TrialSpec& s, const ProgressFn& p) {
    return testing::FakeTrial(c, s, p);
  };
  const int rc = RunCli(static_cast<int>(argv.size()), argv.data(), hooks, out, err);
  if (err_text) *err_text = err.str();
  return rc;
}

// What a merged folder must hold: the tables of one run of the same trials.
TEST(Merge, ShardFoldersMakeTheTablesOfOneRun) {
  TempDir d;
  const std::string sel = "bowl-*,two_spheres-p0-*";
  ASSERT_EQ(Cli({"run", Plan("table2.yaml"), "--out", d / "s0", "--trials", sel, "--shard", "0/2",
                 "--progress", "quiet"}),
            0);
  ASSERT_EQ(Cli({"run", Plan("table2.yaml"), "--out", d / "s1", "--trials", sel, "--shard", "1/2",
                 "--progress", "quiet"}),
            0);
  ASSERT_EQ(Cli({"run", Plan("table2.yaml"), "--out", d / "one", "--trials", sel, "--progress",
                 "quiet"}),
            0);
  std::string err;
  ASSERT_EQ(Cli({"merge", d / "all", d / "s0", d / "s1"}, &err), 0) << err;
  for (const char* table : {"trials.csv", "collisions.csv", "summary.json"})
    EXPECT_EQ(ReadFile(d / "all/" + table), ReadFile(d / "one/" + table)) << table;
  EXPECT_EQ(LoadRecords(d / "all").size(), 10u);
  EXPECT_TRUE(fs::exists(d / "all/report.txt"));
  EXPECT_TRUE(fs::exists(d / "all/trials/bowl-p0-s1.timeline.csv"));
  const auto run = nlohmann::json::parse(ReadFile(d / "all/run.json"));
  ASSERT_EQ(run.at("invocations").size(), 2u) << run.dump(1);  // each shard's
  std::set<std::string> shards;
  for (const auto& [name, info] : run.at("invocations").items()) shards.insert(info.at("shard"));
  EXPECT_EQ(shards, (std::set<std::string>{"0/2", "1/2"}));
}

// Shards that all wrote one shared folder: merge that folder into itself, or elsewhere.
TEST(Merge, OneSharedFolderAndTheSameRecordTwice) {
  TempDir d;
  for (const char* k : {"0/2", "1/2"})
    ASSERT_EQ(Cli({"run", Plan("bowl.yaml"), "--out", d / "shared", "--trials", "0-3", "--shard",
                   k, "--progress", "quiet"}),
              0);
  const auto run = nlohmann::json::parse(ReadFile(d / "shared/run.json"));
  EXPECT_EQ(run.at("invocations").size(), 2u) << "both shards' invocations, not the last one's";
  EXPECT_EQ(MergeRunDirs({d / "shared", {d / "shared"}}).records, 4);
  const MergeResult twice = MergeRunDirs({d / "out", {d / "shared", d / "shared"}});
  EXPECT_EQ(twice.records, 4);
  EXPECT_EQ(twice.copied, 4);
}

// A broken invocation file costs a later run nothing; merge refuses the folder.
TEST(Merge, ABrokenInvocationFileIsLeftOutOfRunJsonAndRefusedByMerge) {
  TempDir d;
  testing::WriteText(d / "a/invocations/x.json", "{\"shard\": ");
  ASSERT_EQ(Cli({"run", Plan("bowl.yaml"), "--out", d / "a", "--trials", "0", "--progress", "quiet"}), 0);
  EXPECT_EQ(nlohmann::json::parse(ReadFile(d / "a/run.json")).at("invocations").size(), 1u);
  EXPECT_THROW(MergeRunDirs({d / "m", {d / "a"}}), std::invalid_argument);
}

TEST(Merge, RefusesTwoDifferentRecordsOfOneTrial) {
  TempDir d;
  ASSERT_EQ(Cli({"run", Plan("bowl.yaml"), "--out", d / "a", "--trials", "0", "--progress", "quiet"}), 0);
  ASSERT_EQ(Cli({"run", Plan("bowl.yaml"), "--out", d / "b", "--trials", "0", "--progress", "quiet"}), 0);
  // The wall clock differs between runs of one trial and is no difference.
  EXPECT_EQ(MergeRunDirs({d / "ok", {d / "a", d / "b"}}).records, 1);
  auto j = nlohmann::json::parse(ReadFile(RecordPath(d / "b", "bowl-p0-s1")));
  j["removed_percent"] = 12.5;
  WriteFileAtomic(RecordPath(d / "b", "bowl-p0-s1"), j.dump(1));
  try {
    MergeRunDirs({d / "bad", {d / "a", d / "b"}});
    FAIL() << "merged two different records";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("two different records of trial bowl-p0-s1"), std::string::npos) << what;
    EXPECT_NE(what.find("'removed_percent'"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(d / "bad")) << "a refused merge writes nothing";
  std::string err;
  EXPECT_EQ(Cli({"merge", d / "bad", d / "a", d / "b"}, &err), 2);
  EXPECT_NE(err.find("bowl-p0-s1"), std::string::npos) << err;
}

TEST(Merge, RefusesRecordsFromDifferentPlans) {
  TempDir d;
  // Two plans named bowl with different trial: settings (table2 vs table2_coarse).
  ASSERT_EQ(Cli({"run", Plan("table2.yaml"), "--out", d / "fine", "--trials", "bowl-p0-s1",
                 "--progress", "quiet"}),
            0);
  ASSERT_EQ(Cli({"run", Plan("table2_coarse.yaml"), "--out", d / "coarse", "--trials",
                 "bowl-p1-s1", "--progress", "quiet"}),
            0);
  try {
    MergeRunDirs({d / "x", {d / "fine", d / "coarse"}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("different trial: configs"), std::string::npos) << e.what();
  }
  // Other plan files, even where no plan name meets another.
  ASSERT_EQ(Cli({"run", Plan("two_spheres.yaml"), "--out", d / "ts", "--trials", "0",
                 "--progress", "quiet"}),
            0);
  try {
    MergeRunDirs({d / "y", {d / "fine", d / "ts"}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ran the plans [table2.yaml]"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(MergeRunDirs({d / "z", {d / "nothing"}}), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::experiments
