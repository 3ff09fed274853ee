#pragma once
// One worker thread that runs jobs one at a time, in the order given. The trial loop
// (trial_loop.cpp) renders a frame and runs the controller on it there while the world steps
// on; the renderer is made, used and destroyed on that one thread, as its GL context
// needs.

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

namespace ctcr::experiments {

class JobThread {
 public:
  JobThread();
  /// Runs the jobs still queued, then joins the thread.
  ~JobThread();
  JobThread(const JobThread&) = delete;
  JobThread& operator=(const JobThread&) = delete;

  /// Queues `job`. The future is ready once it has run; get() rethrows what it threw.
  std::future<void> Run(std::function<void()> job);

 private:
  void Loop();
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::packaged_task<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace ctcr::experiments
