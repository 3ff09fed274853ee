#include "experiments/progress_display.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace ctcr::experiments {

namespace {
// A terminal redraw more often than this only costs time.
constexpr auto kMinRedraw = std::chrono::milliseconds(100);
constexpr int kBarWidth = 24;

std::string Percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%5.1f%%", 100.0 * fraction);
  return buf;
}

// "42 s", "3 min 05 s", "1 h 02 min".
std::string Duration(double s) {
  const long t = std::lround(std::max(0.0, s));
  char buf[48];
  if (t < 60)
    std::snprintf(buf, sizeof buf, "%ld s", t);
  else if (t < 3600)
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", t / 3600, (t % 3600) / 60);
  return buf;
}
}  // namespace

std::string ProgressLine(const Progress& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "P %.17g %.17g ", p.sim_time_s, p.removed_fraction);
  return buf + p.state;
}

bool ParseProgressLine(const std::string& line, Progress& p) {
  int used = 0;
  if (std::sscanf(line.c_str(), "P %lg %lg %n", &p.sim_time_s, &p.removed_fraction, &used) != 2 ||
      used == 0)
    return false;
  p.state = line.substr(static_cast<std::size_t>(used));
  return true;
}

ProgressStyle DetectProgressStyle(int fd) {
  const char* term = std::getenv("TERM");
  if (::isatty(fd) && !(term && std::strcmp(term, "dumb") == 0)) return ProgressStyle::kBars;
  return ProgressStyle::kLines;
}

ProgressDisplay::ProgressDisplay(std::ostream& out, ProgressStyle style, int total)
    : out_(out), style_(style), total_(total), total_cost_(total) {
  // A wrapped bar line would break the cursor-up redraw: clip to the width.
  winsize ws{};
  if (style_ == ProgressStyle::kBars && ::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 &&
      ws.ws_col > 20)
    width_ = ws.ws_col - 1;
}

ProgressDisplay::~ProgressDisplay() {
  std::lock_guard<std::mutex> lock(mu_);
  if (style_ == ProgressStyle::kBars) ClearBarsLocked();
  out_.flush();
}

std::string ProgressDisplay::Bar(double fraction, int width) {
  int n = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width + 0.5);
  return "[" + std::string(n, '#') + std::string(width - n, '.') + "]";
}

void ProgressDisplay::ClearBarsLocked() {
  for (int i = 0; i < drawn_lines_; ++i) out_ << "\x1b[1A\r\x1b[2K";
  drawn_lines_ = 0;
}

void ProgressDisplay::RedrawLocked(bool force) {
  auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < kMinRedraw) return;
  last_draw_ = now;
  ClearBarsLocked();
  for (const auto& s : slots_) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-24s %s %s removed  t=%7.2f s  %s", s.id.c_str(),
                  Bar(s.last.removed_fraction, kBarWidth).c_str(),
                  Percent(s.last.removed_fraction).c_str(), s.last.sim_time_s,
                  s.last.state.c_str());
    out_ << std::string(buf).substr(0, width_) << "\n";
    ++drawn_lines_;
  }
  out_ << "trials " << done_ << "/" << total_ << " done; " << TimeTextLocked() << "\n";
  ++drawn_lines_;
  out_.flush();
}

void ProgressDisplay::Start(const std::string& trial_id) {
  if (style_ == ProgressStyle::kQuiet) return;
  std::lock_guard<std::mutex> lock(mu_);
  slots_.push_back({trial_id, {}, 0.0});
  if (style_ == ProgressStyle::kLines) {
    out_ << "[" << trial_id << "] start\n";
    out_.flush();
  } else {
    RedrawLocked(true);
  }
}

void ProgressDisplay::Update(const std::string& trial_id, const Progress& p) {
  if (style_ == ProgressStyle::kQuiet) return;
  std::lock_guard<std::mutex> lock(mu_);
  auto it = std::find_if(slots_.begin(), slots_.end(),
                         [&](const Slot& s) { return s.id == trial_id; });
  if (it == slots_.end()) return;
  bool state_changed = p.state != it->last.state;
  it->last = p;
  if (style_ == ProgressStyle::kLines) {
    if (state_changed || p.sim_time_s - it->last_line_t_s >= kLineEverySimS) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "[%s] t=%.2f s state=%s removed=%s", trial_id.c_str(),
                    p.sim_time_s, p.state.c_str(), Percent(p.removed_fraction).c_str());
      out_ << buf << "\n";
      out_.flush();
      it->last_line_t_s = p.sim_time_s;
    }
  } else {
    RedrawLocked(false);
  }
}

void ProgressDisplay::Finish(const std::string& trial_id, const std::string& summary) {
  if (style_ == ProgressStyle::kQuiet) return;
  std::lock_guard<std::mutex> lock(mu_);
  slots_.erase(std::remove_if(slots_.begin(), slots_.end(),
                              [&](const Slot& s) { return s.id == trial_id; }),
               slots_.end());
  ++done_;
  ran_cost_ += CostOf(trial_id);
  if (style_ == ProgressStyle::kBars) ClearBarsLocked();
  out_ << "[" << trial_id << "] " << summary << "  (" << done_ << "/" << total_ << "; "
       << TimeTextLocked() << ")\n";
  if (style_ == ProgressStyle::kBars) RedrawLocked(true);
  out_.flush();
}

void ProgressDisplay::SetCosts(const std::map<std::string, double>& cost_by_trial) {
  std::lock_guard<std::mutex> lock(mu_);
  costs_ = cost_by_trial;
  total_cost_ = 0.0;
  for (const auto& [id, c] : costs_) total_cost_ += c;
  // Trials without a cost count 1 each.
  total_cost_ += std::max(0, total_ - static_cast<int>(costs_.size()));
}

double ProgressDisplay::CostOf(const std::string& id) const {
  const auto it = costs_.find(id);
  return it == costs_.end() ? 1.0 : it->second;
}

void ProgressDisplay::SetClockForTest(std::function<std::chrono::steady_clock::time_point()> now) {
  std::lock_guard<std::mutex> lock(mu_);
  now_ = std::move(now);
  start_ = now_();
}

std::string ProgressDisplay::TimeText() {
  std::lock_guard<std::mutex> lock(mu_);
  return TimeTextLocked();
}

std::string ProgressDisplay::TimeTextLocked() const {
  const double elapsed_s = std::chrono::duration<double>(now_() - start_).count();
  std::string s = Duration(elapsed_s) + " elapsed";
  const double left_cost = total_cost_ - ran_cost_ - skipped_cost_;
  if (done_ >= total_) return s;
  if (ran_cost_ <= 0.0) return s + ", time left known after the first trial";
  return s + ", about " + Duration(elapsed_s / ran_cost_ * std::max(0.0, left_cost)) + " left";
}

void ProgressDisplay::Skipped(const std::string& trial_id, const std::string& line) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++done_;
    skipped_cost_ += CostOf(trial_id);
  }
  Note(line);
}

void ProgressDisplay::Note(const std::string& line) {
  if (style_ == ProgressStyle::kQuiet) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (style_ == ProgressStyle::kBars) ClearBarsLocked();
  out_ << line << "\n";
  if (style_ == ProgressStyle::kBars && !slots_.empty()) RedrawLocked(true);
  out_.flush();
}

}  // namespace ctcr::experiments
