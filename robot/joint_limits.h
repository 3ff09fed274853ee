#pragma once
// Joint limits (ctcr-conventions.md plus the configured strokes and alpha
// range), a projection onto them and a uniform sampler.

#include <random>

#include "robot/ctcr_model.h"

namespace ctcr::robot {

/// Slack for round-off of sums like beta + L (m, rad); far below any physical scale.
inline constexpr double kJointLimitTolerance = 1e-12;

/// beta_i <= beta_m <= beta_o <= 0 <= beta_o + L_o <= beta_m + L_m <= beta_i + L_i,
/// beta_k >= -stroke_k and alpha_k in [alpha_min, alpha_max].
bool IsValid(const CtcrModel& model, const Joints& q, double tol = kJointLimitTolerance);

/// Clamps alphas, then beta_outer, beta_middle, beta_inner in that order, each
/// into the interval left by the ones already placed. Keeps the absolute
/// position of every tube it can (the tip depends on absolute positions);
/// identity on valid joints; always returns IsValid() joints.
Joints ProjectToLimits(const CtcrModel& model, const Joints& q);

/// The tube rotations of q moved by whole turns (2 pi) as close to q_ref's as
/// the alpha range allows. Kinematics depend on alpha only through rotations,
/// so the result has the same shape and tip as q; betas are q's. A rotation
/// with no turn-shifted copy in range (range < 2 pi) is kept as it is.
Joints NearestEquivalentRotations(const CtcrModel& model, const Joints& q, const Joints& q_ref);

/// Uniform samples of the valid joint space. The beta ordering constraints are
/// independent boxes in t = (beta_o, beta_m - beta_o, beta_i - beta_m); strokes
/// that cut the box are handled by rejection. Draws from the caller's RNG only.
class JointSampler {
 public:
  explicit JointSampler(const CtcrModel& model);
  Joints Sample(std::mt19937_64& rng) const;

 private:
  const CtcrModel* model_;
  double t_lo_[3];  // box lower bounds of (t_o, t_m, t_i), m; upper bounds are 0
};

/// Uniform double in [0, 1) from 53 random bits; the same on every platform
/// (std::uniform_real_distribution is not).
double UniformUnit(std::mt19937_64& rng);

}  // namespace ctcr::robot
