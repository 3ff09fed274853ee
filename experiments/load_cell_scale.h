#pragma once
// The trial's virtual scale (internal to the trial loop): the phantom mount's
// load cell read every world step, turned into the liquid the sink removed.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <deque>
#include <optional>

namespace ctcr::experiments {

/// The removed liquid as the phantom mount's load cell weighs it: its mean reading over
/// a window that closes a lead before the sink first draws a particle, less its mean over
/// the trial's last window, over g. 0.2 s spans 15 periods of the clamp's mode (74 Hz,
/// Bowl) and one of the pool's slosh (~5 Hz), so neither rings into the means. The lead:
/// the sink pulls the liquid toward its mouth before it removes any, and in the last 0.1 s
/// before the first particle the Bowl's pool weighed 44 uN (3 %o) light; 0.2-0.4 s before,
/// within 1 uN of its seeded weight.
class LoadCellScale {
 public:
  LoadCellScale(double dt_s, double g_m_per_s2)
      : window_(Steps(kWindowS, dt_s)), lead_(Steps(kLeadS, dt_s)), g_(g_m_per_s2) {}
  /// After each world step: its reading, and whether the sink has drawn anything yet.
  void Add(double reading_N, bool removed_any) {
    if (removed_any && !before_ && !last_.empty()) before_ = Mean(0, std::min(window_, last_.size()));
    last_.push_back(reading_N);
    if (last_.size() > window_ + lead_) last_.pop_front();
  }
  /// g; 0 if the sink never drew.
  double RemovedGrams() const {
    const std::size_t n = std::min(window_, last_.size());
    return before_ ? (*before_ - Mean(last_.size() - n, last_.size())) / g_ * 1e3 : 0.0;
  }

 private:
  static constexpr double kWindowS = 0.2, kLeadS = 0.2;
  static std::size_t Steps(double s, double dt_s) {
    return std::max<std::size_t>(1, std::size_t(std::lround(s / dt_s)));
  }
  double Mean(std::size_t i0, std::size_t i1) const {  // of last_[i0, i1)
    double s = 0.0;
    for (std::size_t i = i0; i < i1; ++i) s += last_[i];
    return s / double(i1 - i0);
  }
  std::size_t window_, lead_;
  double g_;
  std::deque<double> last_;  // the last window_ + lead_ readings
  std::optional<double> before_;
};

}  // namespace ctcr::experiments
