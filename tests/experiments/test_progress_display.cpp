// Progress output: bars with cursor control on a terminal, sparse plain lines
// otherwise, nothing when quiet.
#include "experiments/progress_display.h"

#include <gtest/gtest.h>

#include <sstream>
#include <thread>

namespace ctcr::experiments {
namespace {

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(ProgressDisplay, LinesOnStartStateChangeEveryTenSimSecondsAndEnd) {
  std::ostringstream o;
  {
    ProgressDisplay d(o, ProgressStyle::kLines, 1);
    d.Start("bowl-p0-s1");
    d.Update("bowl-p0-s1", {0.0, "Homing", 0.0});
    d.Update("bowl-p0-s1", {5.0, "Homing", 0.0});   // same state, < 10 s: no line
    d.Update("bowl-p0-s1", {10.0, "Homing", 0.0});  // 10 s since the last line
    d.Update("bowl-p0-s1", {11.0, "Suction Liquid", 0.25});
    d.Finish("bowl-p0-s1", "finished");
  }
  const std::string s = o.str();
  EXPECT_EQ(Count(s, "\n"), 5) << s;
  EXPECT_NE(s.find("[bowl-p0-s1] start\n"), std::string::npos) << s;
  EXPECT_NE(s.find("[bowl-p0-s1] t=10.00 s state=Homing removed=  0.0%\n"), std::string::npos) << s;
  EXPECT_NE(s.find("t=11.00 s state=Suction Liquid removed= 25.0%"), std::string::npos) << s;
  EXPECT_NE(s.find("[bowl-p0-s1] finished  (1/1; "), std::string::npos) << s;
  EXPECT_EQ(s.find('\x1b'), std::string::npos) << "no escape codes off a terminal";
}

TEST(ProgressDisplay, BarsRedrawInPlaceOnATerminal) {
  std::ostringstream o;
  {
    ProgressDisplay d(o, ProgressStyle::kBars, 2);
    d.Start("a");
    d.Start("b");
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // past the redraw throttle
    d.Update("a", {3.5, "Move to Liquid", 0.5});
    d.Finish("a", "finished");
  }
  const std::string s = o.str();
  EXPECT_NE(s.find("[############............]  50.0% removed  t=   3.50 s  Move to Liquid"),
            std::string::npos) << s;
  EXPECT_NE(s.find("\x1b[1A\r\x1b[2K"), std::string::npos) << "bars are erased before a redraw";
  EXPECT_NE(s.find("[a] finished  (1/2; "), std::string::npos) << s;
  EXPECT_NE(s.find("trials 1/2 done; "), std::string::npos) << s;
}

// The batch's elapsed wall time and the time left: wall time per cost of the finished
// trials times the cost not yet run (a clock of the test's, so no timing is measured).
TEST(ProgressDisplay, ElapsedAndTimeLeftFromTheFinishedTrialsCosts) {
  std::ostringstream o;
  auto t = std::chrono::steady_clock::time_point{};
  ProgressDisplay d(o, ProgressStyle::kLines, 4);
  d.SetClockForTest([&] { return t; });
  d.SetCosts({{"big", 3.0}, {"a", 1.0}, {"b", 1.0}, {"old", 1.0}});
  EXPECT_EQ(d.TimeText(), "0 s elapsed, time left known after the first trial");
  d.Skipped("old", "[old] skipped");  // its cost leaves the estimate
  d.Start("big");
  t += std::chrono::seconds(90);
  d.Finish("big", "finished");  // 90 s for a cost of 3: 30 s per unit, 2 left
  EXPECT_NE(o.str().find("[big] finished  (2/4; 1 min 30 s elapsed, about 1 min 00 s left)\n"),
            std::string::npos)
      << o.str();
  d.Start("a");
  d.Start("b");
  t += std::chrono::seconds(3600);
  d.Finish("a", "finished");
  EXPECT_EQ(d.TimeText(), "1 h 01 min elapsed, about 15 min 23 s left");  // 3690 s / 4 x 1 = 922.5 s
  d.Finish("b", "finished");
  EXPECT_EQ(d.TimeText(), "1 h 01 min elapsed");  // all done: nothing left to estimate
}

TEST(ProgressDisplay, QuietWritesNothing) {
  std::ostringstream o;
  {
    ProgressDisplay d(o, ProgressStyle::kQuiet, 1);
    d.Start("a");
    d.Update("a", {1.0, "Homing", 0.1});
    d.Note("x");
    d.Finish("a", "finished");
  }
  EXPECT_TRUE(o.str().empty());
}

}  // namespace
}  // namespace ctcr::experiments
