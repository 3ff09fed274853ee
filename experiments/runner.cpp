#include "experiments/runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "experiments/child_process.h"
#include "experiments/record_io.h"
#include "experiments/results.h"
#include "scenes/scenario.h"

namespace ctcr::experiments {

namespace fs = std::filesystem;

namespace {

bool KnownStatus(const std::string& s) {
  return s == "finished" || s == "timeout" || s == "failed";
}

std::string Summary(const TrialRecord& r, double wall_s) {
  char buf[256];
  if (r.status == "failed")
    std::snprintf(buf, sizeof buf, "failed: %s (wall %.1f s)", r.reason.c_str(), wall_s);
  else
    std::snprintf(buf, sizeof buf, "%s: removed %.2f%% in %.2f s sim, %d actions (wall %.1f s)",
                  r.status.c_str(), r.removed_percent, r.execution_time_s, r.actions, wall_s);
  return buf;
}

bool SameSpec(const TrialSpec& a, const TrialSpec& b) {
  return a.plan_name == b.plan_name && a.scenario == b.scenario && a.placement == b.placement &&
         a.seed == b.seed && a.trial_id == b.trial_id;
}

// Fluid threads per trial when `jobs` trials run side by side: their share of the
// cores, at least one. More only wait for a core (records do not depend on the
// count): two coarse Bowl trials at --jobs 2 on 2 cores took 16.7 / 15.2 s with
// one fluid thread each against 21.0 / 16.7 s with two.
int FluidThreadShare(int jobs) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return std::max(1, cores / std::max(jobs, 1));
}

#ifndef CTCR_GIT_COMMIT
#define CTCR_GIT_COMMIT ""
#endif

// The scenario file's hash as the trial reads it; empty where it cannot be read (the
// trial then fails on its own, saying why).
std::string SceneHashOrEmpty(const TrialSpec& spec) {
  try {
    return scenes::ScenarioContentHash(spec.scenario);
  } catch (const std::exception&) {
    return "";
  }
}

// A trial's record, with what it ran on.
TrialRecord Stamped(TrialRecord rec, const std::string& scene_hash) {
  rec.scene_hash = scene_hash;
  rec.build = BuildIdentity();
  return rec;
}

// An exception's message, for a progress line; never empty.
std::string ExceptionText(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return *x.what() ? x.what() : "an exception without a message";
  } catch (...) {
  }
  return "an exception of unknown type";
}

// What a trial left for the summary line and the failed count.
struct Ran {
  TrialRecord rec;
  double wall_s = 0.0;
};

// Timeline first: the record is the completion marker.
// @throws std::runtime_error on I/O.
void WriteRecord(const std::string& out_dir, const PlannedTrial& t, const TrialRecord& rec,
                 double wall_s) {
  WriteFileAtomic(TimelinePath(out_dir, t.spec.trial_id), TimelineCsv(rec));
  WriteFileAtomic(RecordPath(out_dir, t.spec.trial_id),
                  RecordToJson(rec, ConfigToJson(t.config), wall_s));
}

// Runs the trial and writes its files. Whatever the trial throws becomes a failed
// record; only I/O errors leave.
Ran RunAndWrite(const PlannedTrial& t, const TrialConfig& config, const TrialFn& trial_fn,
                const std::string& out_dir, const ProgressFn& progress) {
  auto w0 = std::chrono::steady_clock::now();
  const std::string scene_hash = SceneHashOrEmpty(t.spec);
  Ran ran;
  TrialRecord& rec = ran.rec;
  try {
    rec = trial_fn(config, t.spec, progress);
    if (!KnownStatus(rec.status)) {
      std::string bad = rec.status;
      rec.status = "failed";
      rec.reason = "trial returned unknown status '" + bad + "'" +
                   (rec.reason.empty() ? "" : ": " + rec.reason);
    }
  } catch (const std::exception& e) {
    rec = TrialRecord{};
    rec.status = "failed";
    rec.reason = std::string("exception: ") + e.what();
  } catch (...) {
    rec = TrialRecord{};
    rec.status = "failed";
    rec.reason = "exception of unknown type";
  }
  rec.spec = t.spec;  // the record always names the trial it was asked for
  rec = Stamped(std::move(rec), scene_hash);
  ran.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  WriteRecord(out_dir, t, rec, ran.wall_s);
  return ran;
}

// How a trial's child says that writing the record failed (its last line says why).
constexpr int kChildIoErrorExit = 3;

// RunAndWrite in a child process (child_process.h), which sends its progress as
// ProgressLine and "E <message>" for an I/O error. A trial whose process dies
// without its record is recorded here as failed, with the signal as its reason.
Ran RunInChild(const PlannedTrial& t, const TrialConfig& config, const TrialFn& trial_fn,
               const std::string& out_dir, const ProgressFn& progress, ChildProcesses::Worker& forker) {
  auto w0 = std::chrono::steady_clock::now();
  const std::string scene_hash = SceneHashOrEmpty(t.spec);
  std::string io_error;
  const ChildEnd end = forker.Run(
      [&](const SendLine& send) {
        try {
          RunAndWrite(t, config, trial_fn, out_dir,
                      [&](const Progress& p) { send(ProgressLine(p)); });
          return 0;
        } catch (const std::exception& e) {
          send(std::string("E ") + e.what());
        }
        return kChildIoErrorExit;
      },
      [&](const std::string& line) {
        Progress p;
        if (line.rfind("E ", 0) == 0)
          io_error = line.substr(2);
        else if (ParseProgressLine(line, p))
          progress(p);
      });
  if (end.exit_status == kChildIoErrorExit && !io_error.empty()) throw std::runtime_error(io_error);
  const std::string path = RecordPath(out_dir, t.spec.trial_id);
  if (end.exit_status == 0 && fs::exists(path)) {
    StoredRecord stored = RecordFromJson(ReadFile(path), path);
    return Ran{stored.record, stored.wall_s};
  }
  Ran ran;
  ran.rec = Stamped(TrialRecord{}, scene_hash);
  ran.rec.spec = t.spec;
  ran.rec.status = "failed";
  ran.rec.reason = "crashed: the trial's process " + end.Describe() +
                   (end.signal ? "" : " without a record");
  ran.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  WriteRecord(out_dir, t, ran.rec, ran.wall_s);
  return ran;
}

}  // namespace

const std::string& BuildIdentity() {
  static const std::string id = [] {
    std::string which = CTCR_GIT_COMMIT;
    if (!which.empty()) {
      which = "git " + which;
    } else {
      // No git at configure time (a source tarball): the executable's own bytes.
      std::ifstream in("/proc/self/exe", std::ios::binary);
      std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bit
      char buf[65536];
      bool any = false;
      while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        any = true;
        for (std::streamsize i = 0; i < in.gcount(); ++i) {
          h ^= static_cast<unsigned char>(buf[i]);
          h *= 1099511628211ull;
        }
      }
      char hex[17];
      std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
      which = any ? std::string("exe fnv1a64:") + hex : "unknown";
    }
    return which + "; " + CTCR_BUILD_ID;
  }();
  return id;
}

std::string FramesDir(const std::string& run_dir, const std::string& trial_id) {
  return (fs::path(run_dir) / "frames" / trial_id).string();
}

namespace {

// A record that --resume may keep: of the same spec, config and scene as the plan's now.
void CheckResumable(const StoredRecord& old, const PlannedTrial& t, const std::string& path) {
  if (!SameSpec(old.record.spec, t.spec))
    throw std::invalid_argument(path + ": record is of another trial spec than the plan's " +
                                t.spec.trial_id + "; use another --out");
  if (old.config_json != ConfigToJson(t.config))
    throw std::invalid_argument(path + ": record was made with a different trial: config than "
                                "the plan's now; use another --out (or delete the record)");
  // An edited scenes/data file changes every result of its trials, yet no key of the
  // plan (issue 39). Records from before the hash are not checked.
  if (!old.record.scene_hash.empty()) {
    const std::string now = SceneHashOrEmpty(t.spec);
    if (old.record.scene_hash != now)
      throw std::invalid_argument(
          path + ": trial " + t.spec.trial_id + " was run on scenario '" + t.spec.scenario +
          "' with scene hash " + old.record.scene_hash + ", its file has " +
          (now.empty() ? "none (unreadable)" : now) +
          " now (an edited scenes/data file); use another --out (or delete the record)");
  }
}

// What runs, decided before anything runs, so a wrong --out fails at once; the
// trials --resume skips go into result->skipped_ids.
std::vector<const PlannedTrial*> TrialsToRun(const std::vector<PlannedTrial>& trials, const RunRequest& request,
                                             ProgressDisplay& display, RunResult* result) {
  std::vector<const PlannedTrial*> todo;
  std::vector<std::string> existing;
  for (const auto& t : trials) {
    std::string path = RecordPath(request.out_dir, t.spec.trial_id);
    if (!fs::exists(path)) {
      todo.push_back(&t);
      continue;
    }
    if (!request.resume) {
      existing.push_back(t.spec.trial_id);
      continue;
    }
    StoredRecord old;
    try {
      old = RecordFromJson(ReadFile(path), path);
    } catch (const std::exception& e) {
      display.Note(std::string("unreadable record, running again: ") + e.what());
      todo.push_back(&t);
      continue;
    }
    CheckResumable(old, t, path);
    if (old.record.status == "failed" && request.retry_failed) {
      todo.push_back(&t);
    } else {
      result->skipped_ids.push_back(t.spec.trial_id);
      display.Skipped(t.spec.trial_id,
                      "[" + t.spec.trial_id + "] skipped: record exists (" + old.record.status + ")");
    }
  }
  if (!existing.empty())
    throw std::invalid_argument(request.out_dir + " already holds records of " +
                                std::to_string(existing.size()) + " selected trial(s), e.g. " +
                                existing.front() + "; pass --resume or use another --out");
  return todo;
}

}  // namespace

RunResult RunTrials(const std::vector<PlannedTrial>& trials, const TrialFn& trial_fn,
                    const RunRequest& request, ProgressDisplay& display) {
  if (request.out_dir.empty()) throw std::invalid_argument("--out: a run directory is required");
  if (request.jobs < 1)
    throw std::invalid_argument("--jobs: value " + std::to_string(request.jobs) +
                                " is out of range [1, inf)");
  auto t0 = std::chrono::steady_clock::now();
  RunResult result;

  const std::vector<const PlannedTrial*> todo = TrialsToRun(trials, request, display, &result);
  fs::create_directories(fs::path(request.out_dir) / "trials");
  // What a killed writer left; other tasks' fresh temp files stay (record_io.h).
  for (const fs::path& folder : {fs::path(request.out_dir), fs::path(request.out_dir) / "trials"})
    if (const int n = RemoveStaleTempFiles(folder.string()); n > 0)
      display.Note("removed " + std::to_string(n) + " stale temp file(s) in " + folder.string());

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;            // result, first_error, table regeneration
  ChildProcesses children;  // with process_per_trial
  std::exception_ptr first_error;

  // Trials run side by side (fewer when fewer are to run).
  const int n_threads = static_cast<int>(std::min<std::size_t>(request.jobs, todo.size()));
  auto worker = [&](ChildProcesses::Worker& forker) {
    while (!stop) {
      std::size_t i = next++;
      if (i >= todo.size()) return;
      const PlannedTrial& t = *todo[i];
      TrialConfig config = t.config;
      config.world.fluid.thread_count =
          std::min(config.world.fluid.thread_count, FluidThreadShare(n_threads));
      bool frames_honoured = ApplyFrameOptions(config, request.save_frames,
                                               FramesDir(request.out_dir, t.spec.trial_id));
      if (request.save_frames && !frames_honoured)
        display.Note("[" + t.spec.trial_id + "] --frames: TrialConfig has no save_frames yet");
      display.Start(t.spec.trial_id);
      const ProgressFn progress = [&](const Progress& p) { display.Update(t.spec.trial_id, p); };
      Ran ran;
      bool recorded = false;
      try {
        ran = request.process_per_trial
                  ? RunInChild(t, config, trial_fn, request.out_dir, progress, forker)
                  : RunAndWrite(t, config, trial_fn, request.out_dir, progress);
        recorded = true;
        std::lock_guard<std::mutex> lock(mu);
        result.ran_ids.push_back(t.spec.trial_id);
        if (ran.rec.status == "failed") ++result.failed;
        RegenerateTables(request.out_dir);
      } catch (...) {
        // The progress line says why: on a full disk it read "failed:" and nothing more
        // (issue 39). The I/O errors name the file and the errno text.
        const std::string why = ExceptionText(std::current_exception());
        if (!recorded) {
          ran.rec.status = "failed";
          ran.rec.reason = "no record written: " + why;
        } else {
          display.Note("[" + t.spec.trial_id + "] tables not written: " + why);
        }
        std::lock_guard<std::mutex> lock(mu);
        if (!first_error) first_error = std::current_exception();
        stop = true;
      }
      display.Finish(t.spec.trial_id, Summary(ran.rec, ran.wall_s));
    }
  };

  children.RunWorkers(n_threads, worker);
  if (first_error) std::rethrow_exception(first_error);
  // The tables cover every record of the directory, other runs' too; the caller warns
  // about those they lack.
  RegenerateTables(request.out_dir, &result.unreadable);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace ctcr::experiments
