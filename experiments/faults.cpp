#include "experiments/faults.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ctcr::experiments {

namespace {
// Apart from the trial's other seeded draws (placement jitter, sensor noise): the
// faults' stream is its own.
constexpr std::uint64_t kFaultStream = 0xFA17'5EED'0000'0039ULL;

bool In(double t, double start, double duration) {
  return duration > 0.0 && t >= start && t < start + duration;
}
}  // namespace

FaultInjector::FaultInjector(const FaultConfig& config, std::uint64_t trial_seed)
    : config_(config), rng_(trial_seed ^ kFaultStream) {}

void FaultInjector::Corrupt(controller::Frame& f, const std::optional<Eigen::Vector2d>& tip_px) {
  const std::size_t n = f.depth_m.size();
  if (In(f.stamp_s, config_.burst_start_s, config_.burst_duration_s)) {
    ++counts_.noisy_frames;
    std::normal_distribution<double> rgb(0.0, config_.burst_rgb_sigma);
    std::normal_distribution<double> depth(0.0, config_.burst_depth_sigma_mm * 1e-3);
    for (std::uint8_t& c : f.rgb)
      c = static_cast<std::uint8_t>(std::clamp(std::lround(c + rgb(rng_)), 0L, 255L));
    for (float& d : f.depth_m)
      if (d > 0.0f) d = std::max(0.0f, static_cast<float>(d + depth(rng_)));
  }
  if (config_.depth_hole_fraction > 0.0 && n > 0) {
    ++counts_.depth_hole_frames;
    const auto holes = static_cast<std::size_t>(std::llround(config_.depth_hole_fraction * n));
    std::uniform_int_distribution<std::size_t> pixel(0, n - 1);
    for (std::size_t i = 0; i < holes; ++i) f.depth_m[pixel(rng_)] = 0.0f;
  }
  if (config_.tip_hole_radius_px > 0.0 && tip_px) {
    const double r = config_.tip_hole_radius_px;
    bool any = false;
    for (int v = std::max(0, int(std::floor(tip_px->y() - r)));
         v <= std::min(f.height - 1, int(std::ceil(tip_px->y() + r))); ++v)
      for (int u = std::max(0, int(std::floor(tip_px->x() - r)));
           u <= std::min(f.width - 1, int(std::ceil(tip_px->x() + r))); ++u)
        if ((Eigen::Vector2d(u, v) - *tip_px).squaredNorm() <= r * r) {
          f.depth_m[static_cast<std::size_t>(v) * f.width + u] = 0.0f;
          any = true;
        }
    if (any) ++counts_.tip_hole_frames;
  }
}

FaultDelivery FaultInjector::Tick(controller::Frame frame,
                                  const std::optional<Eigen::Vector2d>& tip_px,
                                  const robot::Joints& q_measured) {
  const double t = frame.stamp_s;
  FaultDelivery out;
  out.q_measured = q_measured;
  if (In(t, config_.freeze_start_s, config_.freeze_duration_s)) {
    if (!frozen_q_) frozen_q_ = q_measured;
    out.q_measured = *frozen_q_;
    ++counts_.frozen_joint_frames;
  } else {
    frozen_q_.reset();
  }

  Corrupt(frame, tip_px);
  // The same three draws every tick, used or not: one fault's setting moves no other's.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> periods(1, config_.max_late_periods);
  const double u_drop = unit(rng_), u_late = unit(rng_);
  const int late_by = periods(rng_);
  std::optional<controller::Frame> delivered;
  if (config_.late_fraction > 0.0) {
    recent_.push_back(frame);
    if (recent_.size() > static_cast<std::size_t>(config_.max_late_periods) + 1)
      recent_.pop_front();
    const std::size_t back = static_cast<std::size_t>(late_by);
    if (u_late < config_.late_fraction && back < recent_.size()) {
      ++counts_.late_frames;
      delivered = recent_[recent_.size() - 1 - back];
    }
  }
  if (!delivered) delivered = std::move(frame);
  if (u_drop < config_.drop_fraction) {
    ++counts_.dropped_frames;
    return out;
  }
  out.frame = std::move(delivered);
  return out;
}

}  // namespace ctcr::experiments
