#include "experiments/runner.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "experiments/record_io.h"
#include "experiments/results.h"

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
  ran.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  WriteRecord(out_dir, t, rec, ran.wall_s);
  return ran;
}

void WriteAll(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the parent is gone; the record still reaches the disk
    done += static_cast<std::size_t>(n);
  }
}

// How the child says that writing the record failed (the message follows on the pipe).
constexpr int kChildIoErrorExit = 3;

// The child's messages on its pipe, one a line: "P <sim_time_s> <removed_fraction>
// <state>" for progress, "E <message>" for an I/O error.
void ChildMain(int fd, pid_t parent, const PlannedTrial& t, const TrialConfig& config,
               const TrialFn& trial_fn, const std::string& out_dir) {
  // A killed batch takes its trials with it rather than leaving them running.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);
  int code = 0;
  try {
    RunAndWrite(t, config, trial_fn, out_dir, [fd](const Progress& p) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "P %.17g %.17g ", p.sim_time_s, p.removed_fraction);
      WriteAll(fd, buf + p.state + "\n");
    });
  } catch (const std::exception& e) {
    WriteAll(fd, std::string("E ") + e.what() + "\n");
    code = kChildIoErrorExit;
  } catch (...) {
    WriteAll(fd, "E unknown error writing the record\n");
    code = kChildIoErrorExit;
  }
  // _exit: the parent's buffered output and atexit handlers are not the child's.
  ::_exit(code);
}

// Why a child that left no record ended.
std::string CrashReason(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = ::strsignal(sig);
    return "crashed: the trial's process was killed by signal " + std::to_string(sig) + " (" +
           (name ? name : "unknown") + ")";
  }
  return "crashed: the trial's process exited with status " +
         std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + " and no record";
}

// RunAndWrite in a forked child, so that a crash (a segfault in a driver, the
// out-of-memory killer) ends only this trial: the parent then records it as failed
// with the signal as its reason. Progress comes back over a pipe.
// `fork_mu` is held from the pipe's making until the parent has closed its write
// end: a child forked by another worker in between would hold that end open, and
// this worker would see no end of its pipe until that other trial ended.
Ran RunInChild(const PlannedTrial& t, const TrialConfig& config, const TrialFn& trial_fn,
               const std::string& out_dir, const ProgressFn& progress, std::mutex& fork_mu) {
  auto w0 = std::chrono::steady_clock::now();
  int fds[2];
  pid_t pid = 0;
  {
    std::lock_guard<std::mutex> lock(fork_mu);
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    const pid_t parent = ::getpid();
    pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
      ::close(fds[0]);
      ChildMain(fds[1], parent, t, config, trial_fn, out_dir);
    }
    ::close(fds[1]);
  }
  std::string io_error, pending;
  char buf[4096];
  for (;;) {
    ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buf, static_cast<std::size_t>(n));
    for (std::size_t eol; (eol = pending.find('\n')) != std::string::npos;) {
      std::string line = pending.substr(0, eol);
      pending.erase(0, eol + 1);
      if (line.rfind("E ", 0) == 0) {
        io_error = line.substr(2);
        continue;
      }
      Progress p;
      int used = 0;
      if (std::sscanf(line.c_str(), "P %lg %lg %n", &p.sim_time_s, &p.removed_fraction, &used) ==
              2 &&
          used > 0) {
        p.state = line.substr(static_cast<std::size_t>(used));
        progress(p);
      }
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  if (WIFEXITED(status) && WEXITSTATUS(status) == kChildIoErrorExit && !io_error.empty())
    throw std::runtime_error(io_error);
  const std::string path = RecordPath(out_dir, t.spec.trial_id);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(path)) {
    StoredRecord stored = RecordFromJson(ReadFile(path), path);
    return Ran{stored.record, stored.wall_s};
  }
  Ran ran;
  ran.rec.spec = t.spec;
  ran.rec.status = "failed";
  ran.rec.reason = CrashReason(status);
  ran.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  WriteRecord(out_dir, t, ran.rec, ran.wall_s);
  return ran;
}

}  // namespace

std::string FramesDir(const std::string& run_dir, const std::string& trial_id) {
  return (fs::path(run_dir) / "frames" / trial_id).string();
}

RunResult RunTrials(const std::vector<PlannedTrial>& trials, const TrialFn& trial_fn,
                    const RunRequest& request, ProgressDisplay& display) {
  if (request.out_dir.empty()) throw std::invalid_argument("--out: a run directory is required");
  if (request.jobs < 1)
    throw std::invalid_argument("--jobs: value " + std::to_string(request.jobs) +
                                " is out of range [1, inf)");
  auto t0 = std::chrono::steady_clock::now();
  RunResult result;

  // Decide what runs before anything runs, so a wrong --out fails at once.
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
    if (!SameSpec(old.record.spec, t.spec))
      throw std::invalid_argument(path + ": record is of another trial spec than the plan's " +
                                  t.spec.trial_id + "; use another --out");
    if (old.config_json != ConfigToJson(t.config))
      throw std::invalid_argument(path + ": record was made with a different trial: config than "
                                  "the plan's now; use another --out (or delete the record)");
    if (old.record.status == "failed" && request.retry_failed) {
      todo.push_back(&t);
    } else {
      result.skipped_ids.push_back(t.spec.trial_id);
      display.Note("[" + t.spec.trial_id + "] skipped: record exists (" + old.record.status + ")");
    }
  }
  if (!existing.empty())
    throw std::invalid_argument(request.out_dir + " already holds records of " +
                                std::to_string(existing.size()) + " selected trial(s), e.g. " +
                                existing.front() + "; pass --resume or use another --out");
  fs::create_directories(fs::path(request.out_dir) / "trials");

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;       // result, first_error, table regeneration
  std::mutex fork_mu;  // see RunInChild
  std::exception_ptr first_error;

  // Trials run side by side (fewer when fewer are to run).
  const int n_threads = static_cast<int>(std::min<std::size_t>(request.jobs, todo.size()));
  auto worker = [&]() {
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
      try {
        ran = request.process_per_trial
                  ? RunInChild(t, config, trial_fn, request.out_dir, progress, fork_mu)
                  : RunAndWrite(t, config, trial_fn, request.out_dir, progress);
        std::lock_guard<std::mutex> lock(mu);
        result.ran_ids.push_back(t.spec.trial_id);
        if (ran.rec.status == "failed") ++result.failed;
        RegenerateTables(request.out_dir);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!first_error) first_error = std::current_exception();
        stop = true;
      }
      display.Finish(t.spec.trial_id, Summary(ran.rec, ran.wall_s));
    }
  };

  if (n_threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int k = 0; k < n_threads; ++k) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  if (first_error) std::rethrow_exception(first_error);
  RegenerateTables(request.out_dir);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace ctcr::experiments
