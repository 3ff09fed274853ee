#include "robot/joint_limits.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ctcr::robot {

namespace {
constexpr int kAlpha = 0, kBeta = 3;  // offsets into Joints
}

bool IsValid(const CtcrModel& m, const Joints& q, double tol) {
  if (!q.allFinite()) return false;
  for (int i = 0; i < 3; ++i) {
    if (q[kAlpha + i] < m.alpha_min_rad() - tol || q[kAlpha + i] > m.alpha_max_rad() + tol) return false;
    if (q[kBeta + i] < -m.tube(i).stroke_m - tol) return false;
  }
  const double bi = q[kBeta + 0], bm = q[kBeta + 1], bo = q[kBeta + 2];
  const double ei = bi + m.tube(0).length_m, em = bm + m.tube(1).length_m, eo = bo + m.tube(2).length_m;
  return bi <= bm + tol && bm <= bo + tol && bo <= tol && eo >= -tol && eo <= em + tol && em <= ei + tol;
}

Joints ProjectToLimits(const CtcrModel& m, const Joints& q_in) {
  Joints q = q_in;
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(q[i])) q[i] = 0.0;  // a NaN from upstream must not survive the projection
  for (int i = 0; i < 3; ++i) q[kAlpha + i] = std::clamp(q[kAlpha + i], m.alpha_min_rad(), m.alpha_max_rad());
  const double Li = m.tube(0).length_m, Lm = m.tube(1).length_m, Lo = m.tube(2).length_m;
  // Outer: [-min(L_o, stroke_o), 0].
  double& bo = q[kBeta + 2];
  bo = std::clamp(bo, -std::min(Lo, m.tube(2).stroke_m), 0.0);
  // Middle: beta_m <= beta_o, end_m >= end_o, beta_m >= -stroke_m (stroke_m >= stroke_o
  // and L_m >= L_o, so the interval is never empty).
  double& bm = q[kBeta + 1];
  bm = std::clamp(bm, std::max(bo + Lo - Lm, -m.tube(1).stroke_m), bo);
  double& bi = q[kBeta + 0];
  bi = std::clamp(bi, std::max(bm + Lm - Li, -m.tube(0).stroke_m), bm);
  return q;
}

Joints NearestEquivalentRotations(const CtcrModel& m, const Joints& q, const Joints& q_ref) {
  constexpr double kTurn = 2.0 * std::numbers::pi;
  Joints out = q;
  for (int i = 0; i < 3; ++i) {
    const double a = q[kAlpha + i];
    const double lo = m.alpha_min_rad(), hi = m.alpha_max_rad();
    // Whole turns to the copy nearest q_ref, then one back inside the range if
    // needed; counted as an integer so that zero turns returns a exactly.
    double turns = std::round((q_ref[kAlpha + i] - a) / kTurn);
    if (a + turns * kTurn > hi) turns -= 1.0;
    if (a + turns * kTurn < lo) turns += 1.0;
    const double b = turns == 0.0 ? a : a + turns * kTurn;
    if (b >= lo && b <= hi) out[kAlpha + i] = b;
  }
  return out;
}

double UniformUnit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

JointSampler::JointSampler(const CtcrModel& model) : model_(&model) {
  t_lo_[0] = -model.tube(2).length_m;                            // beta_o
  t_lo_[1] = model.tube(2).length_m - model.tube(1).length_m;    // beta_m - beta_o
  t_lo_[2] = model.tube(1).length_m - model.tube(0).length_m;    // beta_i - beta_m
}

Joints JointSampler::Sample(std::mt19937_64& rng) const {
  const CtcrModel& m = *model_;
  Joints q;
  // Rejection only when a stroke is shorter than the box allows; the box
  // always contains the fully extended pose, so this terminates.
  for (int attempt = 0;; ++attempt) {
    for (int i = 0; i < 3; ++i)
      q[i] = m.alpha_min_rad() + (m.alpha_max_rad() - m.alpha_min_rad()) * UniformUnit(rng);
    const double to = t_lo_[0] * UniformUnit(rng);
    const double tm = t_lo_[1] * UniformUnit(rng);
    const double ti = t_lo_[2] * UniformUnit(rng);
    q[5] = to;
    q[4] = to + tm;
    q[3] = to + tm + ti;
    if (IsValid(m, q) || attempt > 100000) break;
  }
  return ProjectToLimits(m, q);
}

}  // namespace ctcr::robot
