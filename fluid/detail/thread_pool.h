#pragma once
// A small persistent worker pool (internal to ctcr::fluid). Work is split in
// fixed chunks whose boundaries do not depend on the thread count, and every
// chunk writes only its own outputs, so results are bit-identical for any count.
//
// A fluid sub-step runs some 30 short parallel loops, 10-500 us each, with a few
// us of serial work between them. Waking a sleeping worker through the kernel for
// each one cost a fifth of a 1 mm trial's CPU (1.4 million futex calls in a 20 s
// trial, fluid/MEASUREMENTS.md). So a worker, and the caller waiting for the workers,
// first spin-yield for a short, bounded time (kSpinRounds, about 100 us) and only
// then sleep on a condition variable.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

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
  void Work(int self);
  void RunChunks(int self);
  // Thread t first runs the chunks of its own contiguous block [t C / T, (t+1) C / T),
  // then helps with the others' (one atomic cursor per block). Handing chunks out
  // from one shared cursor made each sweep read half its inputs from the other
  // core's cache: the parallel sweeps cost 33-45% more CPU than alone (fluid/MEASUREMENTS.md).
  struct alignas(64) Block {
    std::atomic<int64_t> next{0};
    int64_t end = 0;
  };
  std::vector<Block> blocks_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_start_, cv_done_;
  // Written by Run before generation_ is advanced (release), read by the workers
  // after they see the new generation (acquire).
  const std::function<void(int64_t)>* fn_ = nullptr;
  std::atomic<int> busy_{0};          // workers still in the current generation
  std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace ctcr::fluid::detail
