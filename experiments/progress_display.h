#pragma once
// Live progress of the trials of a batch: one bar per running trial on a
// terminal, plain lines (start, state changes, every few sim seconds, end)
// otherwise. Thread-safe; trials report from their worker threads.

#include <chrono>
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

  void Start(const std::string& trial_id);
  void Update(const std::string& trial_id, const Progress& p);
  /// `summary` e.g. "finished 99.8% in 27.1 s".
  void Finish(const std::string& trial_id, const std::string& summary);
  /// A message line above the bars (skips, warnings).
  void Note(const std::string& line);

  /// Sim seconds between plain progress lines of one trial.
  static constexpr double kLineEverySimS = 10.0;

 private:
  struct Slot {
    std::string id;
    Progress last;
    double last_line_t_s = 0.0;
  };
  void RedrawLocked(bool force);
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
  std::mutex mu_;
};

}  // namespace ctcr::experiments
