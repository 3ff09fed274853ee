// The ctcr-suction command line driven with the fake trial.
#include "experiments/cli.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "experiments/record_io.h"
#include "tests/experiments/fake_trial.h"
#include "tests/experiments/test_support.h"

namespace ctcr::experiments {
namespace {

using testing::SourceDir;
using testing::TempDir;

struct Cli {
  testing::FakeTrialCounter calls;
  std::ostringstream out, err;
  bool process_per_trial = false;
  DatasetFn dataset;  ///< replaces the default fake when set
  TrialFn trial;      ///< replaces FakeTrial when set
  int Run(std::vector<std::string> args) {
    out.str("");
    err.str("");
    args.insert(args.begin(), "ctcr-suction");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    CliHooks hooks;
    hooks.trial = [this](const TrialConfig& c, const TrialSpec& s, const ProgressFn& p) {
      return testing::FakeTrial(c, s, p, &calls);
    };
    hooks.dataset = [](const TrialConfig&, const TrialSpec&, const DatasetRequest& r,
                       const ProgressFn&) {
      DatasetResult d;
      d.status = std::filesystem::is_directory(r.out_dir) ? "finished" : "failed";
      d.frames = 3;
      return d;
    };
    if (dataset) hooks.dataset = dataset;
    if (trial) hooks.trial = trial;
    hooks.process_per_trial = process_per_trial;
    return RunCli(static_cast<int>(argv.size()), argv.data(), hooks, out, err);
  }
};

std::string Plan(const std::string& n) { return SourceDir() + "/experiments/" + n; }

TEST(Cli, RunSelectionAndShardsThenReport) {
  TempDir d;
  Cli cli;
  ASSERT_EQ(cli.Run({"run", Plan("table2.yaml"), "--out", d.path(), "--trials", "bowl-*,8-9",
                     "--shard", "0/2", "--progress", "lines"}),
            0)
      << cli.err.str();
  EXPECT_EQ(cli.calls.calls, 5);  // 10 selected, every other one
  EXPECT_NE(cli.err.str().find("[bowl-p0-s1] start"), std::string::npos) << cli.err.str();
  ASSERT_EQ(cli.Run({"run", Plan("table2.yaml"), "--out", d.path(), "--trials", "bowl-*,8-9",
                     "--shard", "1/2", "--progress", "quiet"}),
            0)
      << cli.err.str();
  EXPECT_EQ(cli.calls.calls, 10);
  EXPECT_EQ(LoadRecords(d.path()).size(), 10u);
  const std::string info = ReadFile(d / "run.json");
  EXPECT_NE(info.find("native="), std::string::npos) << "run.json names the build: " << info;
  EXPECT_NE(info.find("\"cpu\""), std::string::npos) << info;
  EXPECT_TRUE(std::filesystem::exists(d / "report.txt"));
  EXPECT_NE(cli.out.str().find("Two Spheres"), std::string::npos) << "table covers both shards";

  std::filesystem::remove(d / "trials.csv");
  ASSERT_EQ(cli.Run({"report", d.path()}), 0);
  EXPECT_NE(cli.out.str().find("99.84"), std::string::npos);
  EXPECT_NE(cli.out.str().find("per controller state"), std::string::npos);
  std::string csv = ReadFile(d / "trials.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11) << "report regenerates the tables";
}

TEST(Cli, RerunWithoutResumeIsRefusedAndResumeRunsNothing) {
  TempDir d;
  Cli cli;
  ASSERT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d.path(), "--jobs", "2",
                     "--progress", "quiet"}), 0);
  EXPECT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d.path(), "--progress", "quiet"}), 2);
  EXPECT_NE(cli.err.str().find("--resume"), std::string::npos) << cli.err.str();
  EXPECT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d.path(), "--resume",
                     "--progress", "quiet"}), 0);
  EXPECT_EQ(cli.calls.calls, 8);
}

TEST(Cli, BadPlanExitsWithTheConfigMessage) {
  TempDir d;
  testing::WriteText(d / "bad.yaml", "scenario: bowl\nplacements: [0]\nseeds: [1]\n"
                                     "trial: {sim_time_cap_s: -3}\n");
  Cli cli;
  EXPECT_EQ(cli.Run({"run", d / "bad.yaml", "--out", d / "out"}), 2);
  EXPECT_NE(cli.err.str().find("bad.yaml:4: key 'trial.sim_time_cap_s'"), std::string::npos)
      << cli.err.str();
  EXPECT_EQ(cli.calls.calls, 0);
}

// --costs-from: an earlier run's wall times split the shards; the --out being written
// is refused, since the tasks of an array job must all see the same costs.
TEST(Cli, CostsFromAnEarlierRunSplitTheShardsButNotTheOutItself) {
  TempDir d;
  Cli cli;
  ASSERT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d / "old", "--trials", "0-3",
                     "--progress", "quiet"}),
            0);
  EXPECT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d / "old", "--trials", "0-3",
                     "--costs-from", d / "old", "--resume", "--progress", "quiet"}),
            2);
  EXPECT_NE(cli.err.str().find("is the --out directory itself"), std::string::npos) << cli.err.str();
  // Four equal estimates split 2 + 2; with bowl-p1-s1 measured at 10 s and the others at
  // 1 s it takes shard 0 alone.
  ASSERT_EQ(cli.Run({"list", Plan("bowl.yaml"), "--trials", "0-3", "--shard", "0/2"}), 0);
  EXPECT_EQ(cli.out.str(), "0\tbowl-p0-s1\tbowl\tplacement 0\tseed 1\n"
                           "2\tbowl-p1-s1\tbowl\tplacement 1\tseed 1\n");
  for (const auto& r : LoadRecords(d / "old")) {
    const double wall_s = r.record.spec.trial_id == "bowl-p1-s1" ? 10.0 : 1.0;
    WriteFileAtomic(r.path, RecordToJson(r.record, r.config_json, wall_s));
  }
  ASSERT_EQ(cli.Run({"list", Plan("bowl.yaml"), "--trials", "0-3", "--shard", "0/2",
                     "--costs-from", d / "old"}),
            0)
      << cli.err.str();
  EXPECT_EQ(cli.out.str(), "2\tbowl-p1-s1\tbowl\tplacement 1\tseed 1\n");
}

TEST(Cli, ListShowsIndicesForTrials) {
  Cli cli;
  ASSERT_EQ(cli.Run({"list", Plan("table2.yaml"), "--trials", "8"}), 0);
  EXPECT_EQ(cli.out.str(), "8\ttwo_spheres-p0-s1\ttwo_spheres\tplacement 0\tseed 1\n");
}

// A batch job sees only the exit status (issue 39): failed trials and a selection of
// nothing were exit 0.
TEST(Cli, RunExitsNonZeroWhenATrialFailedOrNothingWasSelected) {
  TempDir d;
  Cli cli;
  cli.trial = [&cli](const TrialConfig& c, const TrialSpec& s, const ProgressFn& p) {
    if (s.trial_id == "bowl-p0-s2") throw std::runtime_error("cache not writable");
    return testing::FakeTrial(c, s, p, &cli.calls);
  };
  EXPECT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d / "a", "--trials", "0-2",
                     "--progress", "quiet"}),
            1)
      << cli.err.str();
  EXPECT_EQ(LoadRecords(d / "a").size(), 3u);  // the failed one recorded, the others ran
  EXPECT_NE(cli.out.str().find("failed 1"), std::string::npos) << cli.out.str();
  EXPECT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d / "b", "--trials", ",",
                     "--progress", "quiet"}),
            2);
  EXPECT_NE(cli.err.str().find("names no trial"), std::string::npos) << cli.err.str();
  EXPECT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d / "c", "--trials", "0",
                     "--progress", "quiet"}),
            0)
      << cli.err.str();
}

TEST(Cli, ReportRefusesAFolderWithoutRecords) {
  TempDir d;
  testing::WriteText(d / "notes.txt", "someone else's folder\n");
  Cli cli;
  EXPECT_EQ(cli.Run({"report", d.path()}), 2);
  EXPECT_NE(cli.err.str().find("holds no trial records"), std::string::npos) << cli.err.str();
  EXPECT_FALSE(std::filesystem::exists(d / "trials.csv"));
  EXPECT_FALSE(std::filesystem::exists(d / "report.txt"));
}

TEST(Cli, DatasetCallsTheHookPerTrialWithItsFolder) {
  TempDir d;
  Cli cli;
  EXPECT_EQ(cli.Run({"dataset", Plan("bowl.yaml"), "--out", d.path(), "--trials", "0-2"}), 0)
      << cli.err.str();
  EXPECT_TRUE(std::filesystem::is_directory(d / "bowl-p1-s1"));
}

// A folder that cannot be made fails its trial, naming the folder, on a worker thread as
// on the main one; the other trials go on and the program returns.
TEST(Cli, DatasetTrialWhoseFolderCannotBeMadeFailsNamingIt) {
  TempDir d;
  testing::WriteText(d / "bowl-p1-s1", "a file where the trial's folder goes\n");
  Cli cli;
  EXPECT_EQ(cli.Run({"dataset", Plan("bowl.yaml"), "--out", d.path(), "--trials", "0-3",
                     "--jobs", "2"}),
            1)
      << cli.err.str();
  const std::string err = cli.err.str();
  EXPECT_NE(err.find("[bowl-p1-s1] failed, 0 frames: cannot create " + (d / "bowl-p1-s1")),
            std::string::npos)
      << err;
  for (const char* id : {"bowl-p0-s1", "bowl-p0-s2", "bowl-p1-s2"})
    EXPECT_TRUE(std::filesystem::is_directory(d / id)) << id;
}

TEST(Cli, RunWarnsAboutRecordsTheTablesLeaveOut) {
  TempDir d;
  testing::WriteText(d / "trials/other-p0-s1.json", "{ not json");
  Cli cli;
  ASSERT_EQ(cli.Run({"run", Plan("bowl.yaml"), "--out", d.path(), "--trials", "0",
                     "--progress", "quiet"}),
            0)
      << cli.err.str();
  EXPECT_NE(cli.err.str().find("warning: tables leave out " + (d / "trials/other-p0-s1.json")),
            std::string::npos)
      << cli.err.str();
}

// With each trial in a child process, a dataset trial's result comes back whole
// and one whose process dies is a failed trial with its signal; the others go on.
TEST(Cli, DatasetTrialsInChildProcessesReportTheirEndAndACrash) {
  TempDir d;
  Cli cli;
  cli.process_per_trial = true;
  cli.dataset = [](const TrialConfig&, const TrialSpec& s, const DatasetRequest&,
                   const ProgressFn&) {
    if (s.trial_id == "bowl-p0-s2") std::abort();
    DatasetResult r;
    r.status = "finished";
    r.frames = 7;
    r.reason = "all frames written";
    return r;
  };
  EXPECT_EQ(cli.Run({"dataset", Plan("bowl.yaml"), "--out", d.path(), "--trials", "0-2",
                     "--jobs", "2"}),
            1)
      << cli.err.str();
  const std::string err = cli.err.str();
  for (const char* id : {"bowl-p0-s1", "bowl-p1-s1"})
    EXPECT_NE(err.find("[" + std::string(id) + "] finished, 7 frames: all frames written"),
              std::string::npos)
        << err;
  EXPECT_NE(err.find("[bowl-p0-s2] failed, 0 frames: crashed: the trial's process was killed "
                     "by signal 6 (Aborted)"),
            std::string::npos)
      << err;
}

TEST(Cli, DescribeListsTrialKeys) {
  Cli cli;
  ASSERT_EQ(cli.Run({"describe"}), 0);
  EXPECT_NE(cli.out.str().find("trial.sim_time_cap_s"), std::string::npos);
}

}  // namespace
}  // namespace ctcr::experiments
