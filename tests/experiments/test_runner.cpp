// The runner: deterministic records whatever --jobs, resume after a kill that
// loses nothing and repeats nothing, failed trials recorded without stopping.
#include "experiments/runner.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "experiments/record_io.h"
#include "experiments/results.h"
#include "scenes/scenario.h"
#include "tests/experiments/fake_trial.h"
#include "tests/experiments/test_support.h"

namespace ctcr::experiments {
namespace {

namespace fs = std::filesystem;
using testing::FakeTrial;
using testing::FakeTrialCounter;
using testing::SourceDir;
using testing::TempDir;

// Exit status the child uses to say "I was killed mid-trial".
constexpr int kKilledExit = 77;

std::vector<PlannedTrial> BowlTrials() {
  return ExpandTrials(LoadPlanFile(SourceDir() + "/experiments/bowl.yaml"));
}

RunResult RunBatch(const std::vector<PlannedTrial>& trials, const TrialFn& fn, const std::string& out,
              int jobs, bool resume = false, bool retry_failed = false) {
  std::ostringstream sink;
  ProgressDisplay display(sink, ProgressStyle::kQuiet, static_cast<int>(trials.size()));
  RunRequest req;
  req.out_dir = out;
  req.jobs = jobs;
  req.resume = resume;
  req.retry_failed = retry_failed;
  return RunTrials(trials, fn, req, display);
}

// A batch with each trial in a child process; `progress_lines` gets the
// display's lines.
RunResult RunBatchInChildren(const std::vector<PlannedTrial>& trials, const TrialFn& fn,
                             const std::string& out, int jobs, std::string* progress_lines) {
  std::ostringstream lines;
  RunResult r;
  {
    ProgressDisplay display(lines, ProgressStyle::kLines, static_cast<int>(trials.size()));
    RunRequest req;
    req.out_dir = out;
    req.jobs = jobs;
    req.process_per_trial = true;
    r = RunTrials(trials, fn, req, display);
  }
  if (progress_lines) *progress_lines = lines.str();
  return r;
}

TrialFn Counting(FakeTrialCounter* c) {
  return [c](const TrialConfig& cfg, const TrialSpec& s, const ProgressFn& p) {
    return FakeTrial(cfg, s, p, c);
  };
}

// Every file of a run directory, records without their wall-time measurement.
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string rel = fs::relative(e.path(), dir).string();
    std::string text = ReadFile(e.path().string());
    if (rel.rfind("trials/", 0) == 0 && e.path().extension() == ".json") {
      auto j = nlohmann::json::parse(text);
      j.erase("wall_s");
      text = j.dump(1);
    }
    out[rel] = text;
  }
  return out;
}

TEST(Runner, RecordsAndTablesAreIdenticalAcrossRunsAndJobs) {
  auto trials = BowlTrials();
  TempDir a, b, c;
  FakeTrialCounter n;
  RunBatch(trials, Counting(&n), a.path(), 1);
  RunBatch(trials, Counting(&n), b.path(), 1);
  RunBatch(trials, Counting(&n), c.path(), 2);
  EXPECT_EQ(n.calls, 3 * 8);
  auto sa = Snapshot(a.path());
  EXPECT_EQ(sa.count("trials.csv"), 1u);
  EXPECT_EQ(sa.count("summary.json"), 1u);
  EXPECT_EQ(sa.count("collisions.csv"), 1u);
  EXPECT_EQ(sa.count("trials/bowl-p3-s2.timeline.csv"), 1u);
  EXPECT_EQ(sa.size(), 3u + 2u * 8u) << "3 tables + record and timeline per trial, no temp files";
  EXPECT_EQ(sa, Snapshot(b.path())) << "two runs of the same plan differ";
  EXPECT_EQ(sa, Snapshot(c.path())) << "--jobs 2 differs from --jobs 1";
}

TEST(Runner, KilledRunResumedLosesNothingAndRepeatsNothing) {
  auto trials = BowlTrials();
  TempDir ref, out;
  RunBatch(trials, Counting(nullptr), ref.path(), 1);

  constexpr int kDieOnCall = 4;  // the child dies inside its 4th trial
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int calls = 0;
    TrialFn dying = [&](const TrialConfig& cfg, const TrialSpec& s, const ProgressFn& p) {
      if (++calls == kDieOnCall) {
        p({1.0, "Suction Liquid", 0.2});
        _exit(kKilledExit);  // no unwinding, no flush: as abrupt as a kill
      }
      return FakeTrial(cfg, s, p);
    };
    try {
      RunBatch(trials, dying, out.path(), 1);
    } catch (...) {
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), kKilledExit);
  std::size_t done_before = LoadRecords(out.path()).size();
  EXPECT_EQ(done_before, static_cast<std::size_t>(kDieOnCall - 1));

  FakeTrialCounter n;
  RunResult r = RunBatch(trials, Counting(&n), out.path(), 2, /*resume=*/true);
  EXPECT_EQ(n.calls, static_cast<int>(trials.size() - done_before)) << "resume repeated a trial";
  EXPECT_EQ(r.skipped_ids.size(), done_before);
  EXPECT_EQ(Snapshot(out.path()), Snapshot(ref.path())) << "resumed run lost or changed something";

  FakeTrialCounter again;
  RunBatch(trials, Counting(&again), out.path(), 1, /*resume=*/true);
  EXPECT_EQ(again.calls, 0) << "a finished run resumed must run nothing";
}

TEST(Runner, ExistingRecordsAreNeverOverwrittenWithoutResume) {
  auto trials = BowlTrials();
  TempDir out;
  RunBatch(trials, Counting(nullptr), out.path(), 1);
  FakeTrialCounter n;
  EXPECT_THROW(RunBatch(trials, Counting(&n), out.path(), 1), std::invalid_argument);
  EXPECT_EQ(n.calls, 0);
}

TEST(Runner, ResumeRefusesRecordsMadeWithAnotherConfig) {
  auto trials = BowlTrials();
  TempDir out;
  RunBatch(trials, Counting(nullptr), out.path(), 1);
  for (auto& t : trials) t.config.sim_time_cap_s += 1.0;
  FakeTrialCounter n;
  EXPECT_THROW(RunBatch(trials, Counting(&n), out.path(), 1, true), std::invalid_argument);
  EXPECT_EQ(n.calls, 0);
}

// Each record keeps the scenario file's content hash and the build; `--resume` over a
// record whose scene hash is not the file's now (an edited scenes/data file, issue 39)
// is refused naming the trial and both hashes. Records from before the hash resume.
TEST(Runner, RecordsKeepSceneHashAndBuildAndResumeRefusesAnotherScene) {
  auto trials = BowlTrials();
  TempDir out;
  RunBatch(trials, Counting(nullptr), out.path(), 2);
  const std::string path = RecordPath(out.path(), "bowl-p0-s1");
  const StoredRecord r = RecordFromJson(ReadFile(path), path);
  EXPECT_EQ(r.record.scene_hash, scenes::ScenarioContentHash("bowl"));
  EXPECT_EQ(r.record.build, BuildIdentity());
  EXPECT_NE(BuildIdentity().find("; "), std::string::npos) << BuildIdentity();
  EXPECT_NE(BuildIdentity().rfind("unknown", 0), 0u) << "neither a commit nor the executable";

  nlohmann::json j = nlohmann::json::parse(ReadFile(path));
  j["scene_hash"] = "fnv1a64:0123456789abcdef";
  WriteFileAtomic(path, j.dump(1));
  FakeTrialCounter n;
  try {
    RunBatch(trials, Counting(&n), out.path(), 1, true);
    ADD_FAILURE() << "resumed over a record of another scene";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("trial bowl-p0-s1"), std::string::npos) << m;
    EXPECT_NE(m.find("fnv1a64:0123456789abcdef"), std::string::npos) << m;
    EXPECT_NE(m.find(scenes::ScenarioContentHash("bowl")), std::string::npos) << m;
  }
  EXPECT_EQ(n.calls, 0);

  j.erase("scene_hash");  // a record from before the hash
  WriteFileAtomic(path, j.dump(1));
  RunBatch(trials, Counting(&n), out.path(), 1, true);
  EXPECT_EQ(n.calls, 0);
}

TEST(Runner, FailedTrialIsRecordedAndTheBatchGoesOn) {
  auto trials = BowlTrials();
  TempDir out;
  FakeTrialCounter n;
  TrialFn flaky = [&](const TrialConfig& cfg, const TrialSpec& s, const ProgressFn& p) {
    if (s.trial_id == "bowl-p1-s2") throw std::runtime_error("solver diverged");
    return FakeTrial(cfg, s, p, &n);
  };
  RunResult r = RunBatch(trials, flaky, out.path(), 2);
  EXPECT_EQ(r.ran_ids.size(), 8u);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(n.calls, 7);
  StoredRecord f = RecordFromJson(ReadFile(RecordPath(out.path(), "bowl-p1-s2")), "f");
  EXPECT_EQ(f.record.status, "failed");
  EXPECT_EQ(f.record.reason, "exception: solver diverged");
  EXPECT_EQ(f.record.spec.trial_id, "bowl-p1-s2");
  std::string csv = ReadFile(out / "trials.csv");
  EXPECT_NE(csv.find(",failed,exception: solver diverged\n"), std::string::npos) << csv;

  // Resume skips the failed trial; --retry-failed runs only it.
  FakeTrialCounter m;
  RunBatch(trials, Counting(&m), out.path(), 1, true);
  EXPECT_EQ(m.calls, 0);
  RunBatch(trials, Counting(&m), out.path(), 1, true, /*retry_failed=*/true);
  EXPECT_EQ(m.calls, 1);
  EXPECT_EQ(RecordFromJson(ReadFile(RecordPath(out.path(), "bowl-p1-s2")), "f").record.status,
            "finished");
}

// A trial whose files cannot be written (a full disk) stops the batch; its progress line
// said "failed:" and nothing more (issue 39). It now names the file and the errno text,
// in the runner's own process and from a trial's child. Here a folder stands where the
// timeline goes, so its rename fails with EISDIR as a full disk fails with ENOSPC.
TEST(Runner, ATrialWhoseFilesCannotBeWrittenSaysWhyOnItsProgressLine) {
  auto trials = BowlTrials();
  trials.resize(1);
  const std::string id = trials[0].spec.trial_id;
  for (const bool in_child : {false, true}) {
    TempDir out;
    fs::create_directories(TimelinePath(out.path(), id));
    std::ostringstream lines;
    {
      ProgressDisplay display(lines, ProgressStyle::kLines, 1);
      RunRequest req;
      req.out_dir = out.path();
      req.process_per_trial = in_child;
      FakeTrialCounter n;
      EXPECT_THROW(RunTrials(trials, Counting(&n), req, display), std::runtime_error);
    }
    const std::string text = lines.str();
    EXPECT_NE(text.find("failed: no record written: cannot rename "), std::string::npos)
        << (in_child ? "child: " : "") << text;
    EXPECT_NE(text.find(TimelinePath(out.path(), id) + ": Is a directory"), std::string::npos)
        << text;
  }
}

// The same files from trials in child processes as in the runner's own, an
// exception in a child included, and the children's progress reaches the
// display.
TEST(Runner, TrialsInChildProcessesWriteTheSameFilesAndReportProgress) {
  auto trials = BowlTrials();
  TrialFn fn = [](const TrialConfig& cfg, const TrialSpec& s, const ProgressFn& p) {
    if (s.trial_id == "bowl-p2-s2") throw std::runtime_error("solver diverged");
    p({0.0, "a state with spaces", 0.0});  // records' names have none; the pipe must keep it
    return FakeTrial(cfg, s, p, nullptr);
  };
  TempDir own, children;
  RunBatch(trials, fn, own.path(), 2);
  std::string lines;
  RunResult r = RunBatchInChildren(trials, fn, children.path(), 2, &lines);
  EXPECT_EQ(r.ran_ids.size(), 8u);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(Snapshot(own.path()), Snapshot(children.path()));
  for (const auto& t : trials) {
    if (t.spec.trial_id == "bowl-p2-s2") continue;  // it throws before its first step
    EXPECT_NE(lines.find("[" + t.spec.trial_id + "] t="), std::string::npos)
        << t.spec.trial_id << "'s progress did not reach the display:\n"
        << lines;
  }
  EXPECT_NE(lines.find("state=a state with spaces removed="), std::string::npos)
      << "a state name with spaces comes through whole:\n"
      << lines;
}

// A trial whose process dies (here it aborts, as a failed assert or a driver
// would) is recorded as failed with the signal, and every other trial of the
// batch runs.
TEST(Runner, ACrashedTrialProcessIsAFailedRecordAndTheBatchGoesOn) {
  auto trials = BowlTrials();
  TrialFn crashing = [](const TrialConfig& cfg, const TrialSpec& s, const ProgressFn& p) {
    if (s.trial_id == "bowl-p1-s2") std::abort();
    if (s.trial_id == "bowl-p3-s1") ::kill(::getpid(), SIGKILL);  // as the OOM killer does
    return FakeTrial(cfg, s, p, nullptr);
  };
  TempDir own, out;
  RunBatch(trials, Counting(nullptr), own.path(), 1);
  RunResult r = RunBatchInChildren(trials, crashing, out.path(), 2, nullptr);
  EXPECT_EQ(r.ran_ids.size(), 8u);
  EXPECT_EQ(r.failed, 2);
  const std::map<std::string, std::string> want = {
      {"bowl-p1-s2", "crashed: the trial's process was killed by signal 6 (Aborted)"},
      {"bowl-p3-s1", "crashed: the trial's process was killed by signal 9 (Killed)"}};
  for (const auto& rec : LoadRecords(out.path())) {
    const std::string& id = rec.record.spec.trial_id;
    if (want.count(id)) {
      EXPECT_EQ(rec.record.status, "failed") << id;
      EXPECT_EQ(rec.record.reason, want.at(id));
      continue;
    }
    const std::string path = RecordPath(own.path(), id);
    EXPECT_EQ(rec.record.status, RecordFromJson(ReadFile(path), path).record.status) << id;
  }
  auto own_files = Snapshot(own.path()), files = Snapshot(out.path());
  for (const char* table : {"trials.csv", "summary.json", "collisions.csv"})
    own_files.erase(table), files.erase(table);
  for (const auto& [id, reason] : want)
    for (const char* ext : {".json", ".timeline.csv"}) {
      const std::string rel = "trials/" + id + ext;
      ASSERT_EQ(files.count(rel), 1u) << rel;
      own_files.erase(rel), files.erase(rel);
    }
  EXPECT_EQ(own_files, files) << "the other trials' files differ from a run without crashes";
  EXPECT_NE(ReadFile(out / "trials.csv").find("killed by signal 6"), std::string::npos);
}

TEST(Runner, UnreadableRecordIsRunAgainOnResume) {
  auto trials = BowlTrials();
  TempDir out;
  RunBatch(trials, Counting(nullptr), out.path(), 1);
  testing::WriteText(RecordPath(out.path(), "bowl-p2-s1"), "{ truncated");
  FakeTrialCounter n;
  RunBatch(trials, Counting(&n), out.path(), 1, true);
  EXPECT_EQ(n.calls, 1);
  EXPECT_EQ(LoadRecords(out.path()).size(), 8u);
}

TEST(Runner, UnknownStatusFromTheTrialBecomesFailed) {
  auto trials = BowlTrials();
  trials.resize(1);
  TempDir out;
  RunBatch(trials, [](const TrialConfig&, const TrialSpec& s, const ProgressFn&) {
        TrialRecord r;
        r.spec = s;
        r.status = "done";
        return r;
      }, out.path(), 1);
  auto recs = LoadRecords(out.path());
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].record.status, "failed");
  EXPECT_NE(recs[0].record.reason.find("'done'"), std::string::npos);
}

// Trials side by side get at most cores / (trials running at once) fluid threads,
// and the record keeps the plan's thread count.
TEST(Runner, TrialsSideBySideShareTheCoresAsFluidThreads) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  for (int count : {1, 3})
    for (int jobs : {1, 2, 8}) {
      auto trials = BowlTrials();
      trials.resize(count);
      for (auto& t : trials) t.config.world.fluid.thread_count = 64;
      TempDir dir;
      std::mutex mu;
      std::vector<int> seen;
      TrialFn fn = [&](const TrialConfig& cfg, const TrialSpec& s, const ProgressFn& p) {
        {
          std::lock_guard<std::mutex> lock(mu);
          seen.push_back(cfg.world.fluid.thread_count);
        }
        return FakeTrial(cfg, s, p, nullptr);
      };
      RunBatch(trials, fn, dir.path(), jobs);
      const int side_by_side = std::min(jobs, count);  // never more workers than trials
      ASSERT_EQ(seen.size(), static_cast<size_t>(count));
      for (int n : seen)
        EXPECT_EQ(n, std::max(1, cores / side_by_side)) << count << " trials, jobs " << jobs;
      for (const auto& rec : LoadRecords(dir.path()))
        EXPECT_NE(rec.config_json.find("\"thread_count\":64"), std::string::npos)
            << "the record keeps the plan's value";
    }
}

struct WithFrames {
  bool save_frames = false;
  std::string frames_dir;
};

TEST(Runner, FramesFlagReachesAConfigThatHasTheFields) {
  WithFrames w;
  EXPECT_TRUE(ApplyFrameOptions(w, true, "/out/frames/t"));
  EXPECT_TRUE(w.save_frames);
  EXPECT_EQ(w.frames_dir, "/out/frames/t");
  WithFrames plan_set{true, "/mine"};
  ApplyFrameOptions(plan_set, false, "/out/frames/t");
  EXPECT_TRUE(plan_set.save_frames) << "a plan's save_frames stays without --frames";
  EXPECT_EQ(plan_set.frames_dir, "/mine");
  WithFrames off;
  ApplyFrameOptions(off, false, "/out/frames/t");
  EXPECT_FALSE(off.save_frames);
  EXPECT_TRUE(off.frames_dir.empty());
  struct NoFrames {
    int x = 0;
  } n;
  EXPECT_FALSE(ApplyFrameOptions(n, true, "/x"));
}

}  // namespace
}  // namespace ctcr::experiments
