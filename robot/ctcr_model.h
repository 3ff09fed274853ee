#pragma once
// Fixed robot model in SI units, built once from a TubeSet. Solvers take it by
// const reference; everything that changes lives in FkState (kinematics.h).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "robot/tube_set.h"

namespace ctcr::robot {

/// Joint vector in the convention order:
/// (alpha_inner, alpha_middle, alpha_outer [rad], beta_inner, beta_middle, beta_outer [m]).
using Joints = Eigen::Matrix<double, 6, 1>;

enum class TubeId { kInner = 0, kMiddle = 1, kOuter = 2 };
const char* ToString(TubeId id);
inline constexpr int kNumTubes = 3;

/// Numerical options of the forward-kinematics solver.
struct FkOptions {
  // One RK4 step per segment between transition points is within 0.01 mm on
  // Table I (robot-notes.md); 25 mm keeps long segments well inside that.
  double max_step_mm = 25.0;           // longest RK4 step, mm
  double backbone_spacing_mm = 2.0;    // largest gap between backbone samples, mm
  double residual_tol_per_m = 1e-9;    // |u_z(distal end)| accepted as torque free, 1/m
  int max_newton_iterations = 25;

  template <class A>
  void Serialize(A& a) {
    a("max_step_mm", max_step_mm, 1e-3, 1e4, "Longest RK4 integration step in mm");
    a("backbone_spacing_mm", backbone_spacing_mm, 1e-2, 100.0,
      "Largest spacing of the sampled backbone in mm");
    a("residual_tol_per_m", residual_tol_per_m, 1e-15, 1.0,
      "Shooting tolerance on the distal torsions in 1/m");
    a("max_newton_iterations", max_newton_iterations, 1, 1000, "Newton iterations per solve");
  }
};

/// One tube in SI.
struct TubeSI {
  double straight_length_m;
  double curved_length_m;
  double length_m;
  double kappa_per_m;
  double EI_Nm2;        // bending stiffness, N m^2
  double GJ_Nm2;        // torsional stiffness, N m^2
  double outer_radius_m;
  double stroke_m;
};

class CtcrModel {
 public:
  /// @throws std::invalid_argument when tubes.Check() or the options fail.
  explicit CtcrModel(const TubeSet& tubes = TubeSet{}, const FkOptions& fk = FkOptions{});

  const TubeSI& tube(TubeId id) const { return tubes_[static_cast<int>(id)]; }
  const TubeSI& tube(int i) const { return tubes_[i]; }
  const TubeSet& tube_set() const { return params_; }
  const FkOptions& fk_options() const { return fk_; }
  double alpha_min_rad() const { return params_.alpha_min_rad; }
  double alpha_max_rad() const { return params_.alpha_max_rad; }
  /// Home joints (SI) from the tube set.
  Joints Home() const;
  /// FNV-1a hash of every parameter that changes the model or its joint space
  /// (tube constants, strokes, alpha range, FK options); keys the table cache.
  std::uint64_t ParamHash() const { return hash_; }

 private:
  TubeSet params_;
  FkOptions fk_;
  std::array<TubeSI, kNumTubes> tubes_{};
  std::uint64_t hash_ = 0;
};

/// Joints from the tool/file convention (beta in mm) and back.
Joints JointsFromRadMm(const Eigen::Matrix<double, 6, 1>& q_rad_mm);
Eigen::Matrix<double, 6, 1> JointsToRadMm(const Joints& q);

}  // namespace ctcr::robot
