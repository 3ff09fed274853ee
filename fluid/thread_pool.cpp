#include "fluid/detail/thread_pool.h"

#include <algorithm>

namespace ctcr::fluid::detail {
namespace {

// Spin-wait rounds before sleeping. Each round yields the core: on an idle core
// the yield returns at once (a spin of ~1 us per round, some 100 us in all, longer
// than the serial gaps between the loops of a sub-step), while on a core shared
// with other runnable threads (trials run side by side, other jobs) it hands the
// core over instead of burning it: pure pause-spinning doubled the wall time of
// two trials run side by side on 2 cores.
constexpr int kSpinRounds = 128;

// Returns once done() holds: yield-spins first, then sleeps on cv under mu. The
// thread that makes done() true changes it under mu (or notifies under mu), so
// the check inside wait() cannot miss it.
template <class Done>
void SpinThenWait(std::mutex& mu, std::condition_variable& cv, Done done) {
  for (int k = 0; k < kSpinRounds && !done(); ++k) std::this_thread::yield();
  if (done()) return;
  std::unique_lock<std::mutex> lock(mu);
  cv.wait(lock, done);
}

}  // namespace

ThreadPool::ThreadPool(int threads) : blocks_(std::max(threads, 1)) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { Work(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_.store(true);
  }
  cv_start_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::Run(int64_t chunks, const std::function<void(int64_t)>& fn) {
  if (chunks <= 0) return;
  if (workers_.empty() || chunks == 1) {
    for (int64_t c = 0; c < chunks; ++c) fn(c);
    return;
  }
  fn_ = &fn;
  const int64_t threads = size();
  for (int64_t t = 0; t < threads; ++t) {
    blocks_[t].next.store(t * chunks / threads, std::memory_order_relaxed);
    blocks_[t].end = (t + 1) * chunks / threads;
  }
  busy_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  {
    // Under the lock, so that a worker checking its wait predicate cannot miss it.
    std::lock_guard<std::mutex> lock(mu_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  cv_start_.notify_all();  // no system call when every worker is spinning
  RunChunks(0);
  SpinThenWait(mu_, cv_done_, [this] { return busy_.load(std::memory_order_acquire) == 0; });
  fn_ = nullptr;
}

void ThreadPool::RunChunks(int self) {
  const std::function<void(int64_t)>& fn = *fn_;
  const int threads = size();
  for (int k = 0; k < threads; ++k) {  // its own block first, then the next ones
    Block& b = blocks_[(self + k) % threads];
    for (int64_t c; (c = b.next.fetch_add(1)) < b.end;) fn(c);
  }
}

void ThreadPool::Work(int self) {
  uint64_t seen = 0;
  for (;;) {
    SpinThenWait(mu_, cv_start_, [&] {
      return stop_.load(std::memory_order_acquire) ||
             generation_.load(std::memory_order_acquire) != seen;
    });
    if (stop_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    RunChunks(self);
    if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // The lock orders this notify after the caller's predicate check.
      std::lock_guard<std::mutex> lock(mu_);
      cv_done_.notify_one();
    }
  }
}

}  // namespace ctcr::fluid::detail
