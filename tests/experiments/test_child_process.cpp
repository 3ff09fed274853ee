// ChildProcesses: a body's lines and exit reach the parent; a killed child is reported by
// its signal; and no child is forked while another thread of the parent is working
// (the gate that keeps a child from inheriting a lock held for ever, child_process.h).
#include "experiments/child_process.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace ctcr::experiments {
namespace {

TEST(ChildProcesses, PassesTheBodysLinesInOrderAndItsExitStatus) {
  ChildProcesses children;
  ChildProcesses::Worker forker(children);
  std::vector<std::string> lines;
  const ChildEnd end = forker.Run(
      [](const SendLine& send) {
        for (int k = 0; k < 100; ++k) send("line " + std::to_string(k));
        return 7;
      },
      [&](const std::string& line) { lines.push_back(line); });
  EXPECT_EQ(end.signal, 0);
  EXPECT_EQ(end.exit_status, 7);
  ASSERT_EQ(lines.size(), 100u);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(lines[k], "line " + std::to_string(k));
}

TEST(ChildProcesses, AKilledChildIsReportedByItsSignal) {
  ChildProcesses children;
  ChildProcesses::Worker forker(children);
  const ChildEnd end = forker.Run(
      [](const SendLine&) { std::raise(SIGKILL); return 0; }, [](const std::string&) {});
  EXPECT_EQ(end.signal, SIGKILL);
  EXPECT_EQ(end.exit_status, -1);
  EXPECT_NE(end.Describe().find("signal 9"), std::string::npos) << end.Describe();
}

// The child is a copy of the parent's memory at the fork: it reports what another
// thread was doing then. That thread works (holds its Worker) for a while, marked in
// `working`; the fork must wait for it to finish.
TEST(ChildProcesses, ForksOnlyWhileNoOtherThreadIsWorking) {
  ChildProcesses children;
  std::atomic<bool> working{false}, started{false};
  std::thread other([&] {
    ChildProcesses::Worker forker(children);
    working = true;
    started = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // allocating, say
    working = false;
  });
  while (!started) std::this_thread::yield();
  ChildProcesses::Worker forker(children);
  std::string seen;
  forker.Run(
      [&](const SendLine& send) { send(working ? "working" : "idle"); return 0; },
      [&](const std::string& line) { seen = line; });
  other.join();
  EXPECT_EQ(seen, "idle") << "the child was forked while another thread worked";
}

// A thread waiting inside Run (on its child) holds nothing: another thread forks
// meanwhile. The first child waits for a byte the second child writes; were the
// second fork held until the first child ended, it would give up after 20 s.
TEST(ChildProcesses, AThreadWaitingOnItsChildDoesNotHoldTheFork) {
  int relay[2];
  ASSERT_EQ(::pipe(relay), 0);
  ChildProcesses children;
  std::string first;
  std::atomic<bool> first_started{false};
  std::thread waiter([&] {
    ChildProcesses::Worker forker(children);
    forker.Run(
        [&](const SendLine& send) {
          send("started");
          pollfd p{relay[0], POLLIN, 0};
          send(::poll(&p, 1, 20000) == 1 ? "relayed" : "timed out");
          return 0;
        },
        [&](const std::string& line) {
          if (line == "started") first_started = true;
          else first = line;
        });
  });
  while (!first_started) std::this_thread::yield();
  {
    ChildProcesses::Worker forker(children);
    forker.Run(
        [&](const SendLine&) { return ::write(relay[1], "x", 1) == 1 ? 0 : 1; },
        [](const std::string&) {});
  }
  waiter.join();
  ::close(relay[0]);
  ::close(relay[1]);
  EXPECT_EQ(first, "relayed");
}

// RunWorkers: work on that many threads, the caller's one of them, each its own Worker;
// an exception out of one reaches the caller once all have ended.
TEST(ChildProcesses, RunWorkersRunsEachThreadsWorkAndRethrowsTheFirstError) {
  ChildProcesses children;
  std::mutex mu;
  std::vector<std::thread::id> ids;
  std::atomic<int> ended{0};
  EXPECT_THROW(children.RunWorkers(3,
                                   [&](ChildProcesses::Worker& forker) {
                                     const ChildEnd end = forker.Run(
                                         [](const SendLine&) { return 0; }, [](const std::string&) {});
                                     EXPECT_EQ(end.exit_status, 0);
                                     bool first = false;
                                     {
                                       std::lock_guard<std::mutex> lock(mu);
                                       ids.push_back(std::this_thread::get_id());
                                       first = ids.size() == 1;
                                     }
                                     ++ended;
                                     if (first) throw std::runtime_error("first");
                                   }),
               std::runtime_error);
  EXPECT_EQ(ended, 3);
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_NE(ids[0], ids[1]);
  EXPECT_NE(ids[1], ids[2]);
  EXPECT_NE(ids[0], ids[2]);
  EXPECT_NE(std::find(ids.begin(), ids.end(), std::this_thread::get_id()), ids.end());
}

}  // namespace
}  // namespace ctcr::experiments
