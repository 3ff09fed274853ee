#pragma once
// Live progress of the trials of a batch: one bar per running trial on a
// terminal, plain lines (start, state changes, every few sim seconds, end)
// otherwise, each finished trial with the batch's elapsed wall time and an estimate of
// the time left. Thread-safe; trials report from their worker threads.

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/trial.h"

namespace ctcr::experiments {

enum class ProgressStyle { kBars, kLines, kQuiet };

/// kBars when `fd` is a terminal (and TERM is not "dumb"), kLines otherwise.
ProgressStyle DetectProgressStyle(int fd);

/// Progress as one line of text, "P <sim_time_s> <removed_fraction> <state>", for a
/// trial in a child process to send to its parent (child_process.h).
std::string ProgressLine(const Progress& p);
/// Reads a ProgressLine; false (and `p` unspecified) for any other line.
bool ParseProgressLine(const std::string& line, Progress& p);

class ProgressDisplay {
 public:
  /// `total` trials in this batch; `out` outlives the display.
  ProgressDisplay(std::ostream& out, ProgressStyle style, int total);
  ~ProgressDisplay();
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;

  /// Each trial's cost (cost.h; any unit): the estimate of the time left is the wall time
  /// so far per cost of the finished trials times the cost not yet run. Without it every
  /// trial costs 1. Call before the first trial starts.
  void SetCosts(const std::map<std::string, double>& cost_by_trial);

  void Start(const std::string& trial_id);
  void Update(const std::string& trial_id, const Progress& p);
  /// `summary` e.g. "finished 99.8% in 27.1 s".
  void Finish(const std::string& trial_id, const std::string& summary);
  /// A message line above the bars (skips, warnings).
  void Note(const std::string& line);
  /// A trial that does not run (its record exists): counted done, and out of the estimate.
  void Skipped(const std::string& trial_id, const std::string& line);

  /// "3 s elapsed, about 1 min 20 s left" (nothing left once every trial is done; no
  /// estimate before one has finished).
  std::string TimeText();

  /// Tests: the clock that elapsed time is read from (steady_clock by default).
  void SetClockForTest(std::function<std::chrono::steady_clock::time_point()> now);

  /// Sim seconds between plain progress lines of one trial.
  static constexpr double kLineEverySimS = 10.0;

 private:
  struct Slot {
    std::string id;
    Progress last;
    double last_line_t_s = 0.0;
  };
  void RedrawLocked(bool force);
  std::string TimeTextLocked() const;
  double CostOf(const std::string& id) const;
  void ClearBarsLocked();
  static std::string Bar(double fraction, int width);

  std::ostream& out_;
  ProgressStyle style_;
  int total_;
  int done_ = 0;
  std::vector<Slot> slots_;  // running trials in start order
  int drawn_lines_ = 0;
  std::size_t width_ = 200;  // columns a bar line may use
  std::chrono::steady_clock::time_point last_draw_{};
  std::function<std::chrono::steady_clock::time_point()> now_ = std::chrono::steady_clock::now;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::map<std::string, double> costs_;
  double total_cost_ = 0.0;    // of the batch
  double ran_cost_ = 0.0;      // of the trials that finished here
  double skipped_cost_ = 0.0;  // of those that did not run
  std::mutex mu_;
};

}  // namespace ctcr::experiments
