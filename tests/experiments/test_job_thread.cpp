// JobThread: jobs run in order, on one thread that is not the caller's, and a job's
// exception reaches the caller through its future.
#include "experiments/job_thread.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

namespace ctcr::experiments {
namespace {

TEST(JobThread, RunsJobsInOrderOnOneOtherThread) {
  std::vector<int> order;
  std::vector<std::thread::id> ids;
  std::vector<std::future<void>> done;
  {
    JobThread worker;
    for (int k = 0; k < 50; ++k)
      done.push_back(worker.Run([&, k] {
        order.push_back(k);
        ids.push_back(std::this_thread::get_id());
      }));
    done.front().get();
  }  // the destructor runs what is still queued
  ASSERT_EQ(order.size(), 50u);
  for (int k = 0; k < 50; ++k) EXPECT_EQ(order[k], k);
  for (const auto& id : ids) {
    EXPECT_EQ(id, ids.front()) << "every job on the same thread";
    EXPECT_NE(id, std::this_thread::get_id()) << "not on the caller's";
  }
  for (size_t k = 1; k < done.size(); ++k) EXPECT_NO_THROW(done[k].get());
}

TEST(JobThread, AJobsExceptionReachesTheCallerAndLaterJobsStillRun) {
  JobThread worker;
  std::future<void> bad = worker.Run([] { throw std::runtime_error("render failed"); });
  bool ran = false;
  std::future<void> next = worker.Run([&] { ran = true; });
  EXPECT_THROW(
      {
        try {
          bad.get();
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "render failed");
          throw;
        }
      },
      std::runtime_error);
  next.get();
  EXPECT_TRUE(ran);
}

}  // namespace
}  // namespace ctcr::experiments
