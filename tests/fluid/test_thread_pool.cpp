#include "fluid/detail/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

namespace ctcr::fluid::detail {
namespace {

// Runs back to back: the workers catch each generation while spinning. Every
// chunk must run exactly once per Run; a lost wake-up hangs (CTest's timeout).
TEST(ThreadPool, EveryChunkRunsOnceOverManyBackToBackRuns) {
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> hits(64);
    for (int run = 0; run < 5000; ++run) {
      const int64_t chunks = run % 65;  // 0 and 1 take the inline path
      for (auto& h : hits) h.store(0);
      pool.Run(chunks, [&](int64_t c) { hits[c].fetch_add(1); });
      for (int64_t c = 0; c < 64; ++c)
        ASSERT_EQ(hits[c].load(), c < chunks ? 1 : 0)
            << "threads " << threads << " run " << run << " chunk " << c;
    }
  }
}

// Gaps longer than the spin: the workers sleep on the condition variable
// between runs and must still be woken, and the caller must be woken by the last
// worker when it waits longer than its own spin.
TEST(ThreadPool, WakesSleepingWorkersAndCaller) {
  ThreadPool pool(3);
  const std::thread::id caller = std::this_thread::get_id();
  for (int run = 0; run < 20; ++run) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::atomic<int> sum{0};
    pool.Run(8, [&](int64_t c) {
      // Chunks on a worker are slow, so the caller runs out of its spin first.
      if (std::this_thread::get_id() != caller)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      sum.fetch_add(static_cast<int>(c) + 1);
    });
    ASSERT_EQ(sum.load(), 36) << "run " << run;
  }
}

// Uses every thread: with chunks that wait for each other, a pool that ran them
// all on one thread would deadlock (bounded here by a timeout flag).
TEST(ThreadPool, RunsChunksConcurrently) {
  ThreadPool pool(2);
  std::atomic<int> arrived{0};
  std::atomic<bool> both{false};
  pool.Run(2, [&](int64_t) {
    arrived.fetch_add(1);
    const auto t0 = std::chrono::steady_clock::now();
    while (arrived.load() < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
      std::this_thread::yield();
    if (arrived.load() == 2) both.store(true);
  });
  EXPECT_TRUE(both.load());
}

// Thread t starts on its own contiguous block of chunks (here [0, 4) for the
// caller, [4, 8) for the worker), so a sweep reads mostly what the same core wrote
// in the sweep before. Chunks of 10 ms: the caller would steal chunk 4 only if the
// worker woke 40 ms late.
TEST(ThreadPool, EachThreadStartsOnItsOwnBlock) {
  ThreadPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::thread::id> ran_on(8);
  pool.Run(8, [&](int64_t c) {
    ran_on[c] = std::this_thread::get_id();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  });
  EXPECT_EQ(ran_on[0], caller);
  EXPECT_NE(ran_on[4], caller);
}

}  // namespace
}  // namespace ctcr::fluid::detail
