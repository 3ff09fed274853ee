#pragma once
// A function run in a forked child process that sends lines back to its parent:
// a crash in it (a segfault in the GL driver, the out-of-memory killer) ends the
// child, not the batch. Used for each trial of `run` and `dataset`.

#include <functional>
#include <mutex>
#include <string>

namespace ctcr::experiments {

/// How a child process ended.
struct ChildEnd {
  int exit_status = -1;  ///< the body's return value; -1 when killed
  int signal = 0;        ///< the signal that killed it (0: it exited)
  /// "was killed by signal 11 (Segmentation fault)" or "exited with status 3".
  std::string Describe() const;
};

/// Sends one line (no '\n' in it) to the parent.
using SendLine = std::function<void(const std::string&)>;

/// Forks children for callers on several threads at once.
class ChildProcesses {
 public:
  /// Runs `body` in a forked child; its return value is the child's exit status.
  /// The lines it sends reach `on_line`, in order, on the calling thread, which
  /// returns once the child has ended. An exception the body lets out ends the
  /// child with status 1. A child whose parent dies is killed (SIGKILL), so a
  /// killed batch leaves no trial running.
  /// @throws std::runtime_error if the child cannot be made or waited for.
  ChildEnd Run(const std::function<int(const SendLine&)>& body, const SendLine& on_line);

 private:
  // Held from a pipe's making until the parent has closed its write end: a child
  // forked by another thread in between would inherit that end, and this caller
  // would see no end of its pipe until that other child ended.
  std::mutex fork_mu_;
};

}  // namespace ctcr::experiments
