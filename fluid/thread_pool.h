#pragma once
// A small persistent worker pool (internal to ctcr::fluid). Work is split in
// fixed chunks whose boundaries do not depend on the thread count, and every
// chunk writes only its own outputs, so results are bit-identical for any count.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>
#include <atomic>

namespace ctcr::fluid::detail {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls fn(chunk) for chunk in [0, chunks), on all threads; returns when done.
  void Run(int64_t chunks, const std::function<void(int64_t)>& fn);

 private:
  void Work();
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_start_, cv_done_;
  const std::function<void(int64_t)>* fn_ = nullptr;
  int64_t chunks_ = 0;
  std::atomic<int64_t> next_{0};
  int busy_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace ctcr::fluid::detail
