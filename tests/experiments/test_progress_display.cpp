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
  EXPECT_NE(s.find("[bowl-p0-s1] finished  (1/1)\n"), std::string::npos) << s;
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
  EXPECT_NE(s.find("[a] finished  (1/2)\n"), std::string::npos) << s;
  EXPECT_NE(s.find("trials 1/2 done"), std::string::npos) << s;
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
