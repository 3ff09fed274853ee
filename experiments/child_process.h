#pragma once
// A function run in a forked child process that sends lines back to its parent:
// a crash in it (a segfault in the GL driver, the out-of-memory killer) ends the
// child, not the batch. Used for each trial of `run` and `dataset`.

#include <functional>
#include <shared_mutex>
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
///
/// The child of a multi-threaded parent gets a copy of every lock as it was at the
/// fork, held by threads that do not exist in it: a lock another thread held then is
/// held for ever there. glibc's malloc takes its locks across fork; ASan's allocator
/// (GCC 12) does not, and a trial child hung in it for good (`make test
/// SANITIZE=address,undefined`, test_closed_loop_determinism, 2 jobs). So the threads
/// that fork are RunWorkers', each forking through its own Worker: a Worker forks only
/// while every other one is waiting on its child (pipe or exit), where it holds nothing,
/// and no thread starts or ends (which allocates and frees) while another may fork.
class ChildProcesses {
 public:
  /// A thread's claim to be working: made when the thread starts its work (one per
  /// thread), given up only while Run waits.
  class Worker {
   public:
    explicit Worker(ChildProcesses& c) : owner_(c), working_(c.gate_) {}

    /// Runs `body` in a forked child; its return value is the child's exit status.
    /// The lines it sends reach `on_line`, in order, on the calling thread, which
    /// returns once the child has ended. An exception the body lets out ends the
    /// child with status 1. A child whose parent dies is killed (SIGKILL), so a
    /// killed batch leaves no trial running.
    /// @throws std::runtime_error if the child cannot be made or waited for.
    ChildEnd Run(const std::function<int(const SendLine&)>& body, const SendLine& on_line);

   private:
    ChildProcesses& owner_;
    std::shared_lock<std::shared_mutex> working_;
  };

  /// Calls work(worker) on `threads` threads at once (the caller's one of them; at
  /// least 1), each with its own Worker, and returns when all have returned: they
  /// start their work together and end together. An exception out of work is
  /// rethrown here (the first), after every thread has ended.
  void RunWorkers(int threads, const std::function<void(Worker&)>& work);

 private:
  // Shared by the working Workers, exclusive from a pipe's making until the parent has
  // closed its write end: a child forked by another thread in between would also
  // inherit that end, and this caller would see no end of its pipe until that other
  // child ended.
  std::shared_mutex gate_;
};

}  // namespace ctcr::experiments
