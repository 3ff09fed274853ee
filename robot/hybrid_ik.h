#pragma once
// Hybrid differential IK of Algorithm 1: iterate WDLS steps toward a tip
// position; when the cosine similarity between the motion a step predicts and
// the motion asked for falls below a threshold, jump to the lookup-table
// solution and refine it by WDLS.

#include <Eigen/Core>
#include <memory>

#include "robot/kinematics.h"
#include "robot/lookup_table.h"
#include "robot/wdls.h"

namespace ctcr::robot {

struct IkConfig {
  WdlsConfig wdls;
  int max_iterations = 400;
  double tolerance_mm = 0.02;         // converged when |target - tip| below this, mm
  double max_step_mm = 5.0;           // v0 clamped to this length per iteration, mm
  double cosine_threshold = 0.8;      // below: fall back to the table (paper, Alg. 1)
  int stall_iterations = 10;          // no 0.1% progress for this many iterations: give up/fall back
  int table_window_cells = -1;        // -1: the table's own window
  int max_table_jumps = 8;            // table jumps per solve, each to a new sample
  // v1 is scaled by min(1, |error| / penalty_fade_mm): the tube-end penalty
  // shapes the approach, but a fixed point of J^T W0 e + W1 v1 = 0 would
  // otherwise leave the tip ~0.1-1 mm off the target near the limits.
  double penalty_fade_mm = 5.0;

  template <class A>
  void Serialize(A& a) {
    a("wdls", wdls, "Weighted damped least squares weights");
    a("max_iterations", max_iterations, 1, 100000, "WDLS iterations per solve");
    a("tolerance_mm", tolerance_mm, 1e-6, 100.0, "Position tolerance in mm");
    a("max_step_mm", max_step_mm, 1e-3, 1000.0, "Longest task-space step per iteration in mm");
    a("cosine_threshold", cosine_threshold, -1.0, 1.0,
      "Cosine similarity of predicted vs desired tip motion below which the table is used");
    a("stall_iterations", stall_iterations, 1, 100000,
      "Iterations without 0.1% progress before falling back to the table or stopping");
    a("table_window_cells", table_window_cells, -1, 1000, "Table query window, -1 = table default");
    a("max_table_jumps", max_table_jumps, 0, 1000, "Table jumps per solve, each to a new sample (a lookup finding none closer is no jump)");
    a("penalty_fade_mm", penalty_fade_mm, 1e-6, 1e6,
      "Tip error below which the tube-end penalty fades out linearly, mm");
  }
};

struct IkRequest {
  Eigen::Vector3d p_B_target = Eigen::Vector3d::Zero();  // m, base frame
  Joints q_current = Joints::Zero();                     // start (projected onto the limits)
  bool allow_table = true;   // false: WDLS only
  int max_iterations = -1;   // -1: IkConfig::max_iterations
};

struct IkResult {
  Joints q = Joints::Zero();  // always IsValid()
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;      // |target - tip(q)|, m
  bool used_table = false;
  Eigen::Vector3d p_B_tip = Eigen::Vector3d::Zero();  // tip at q, m
};

class HybridIk {
 public:
  /// @throws std::invalid_argument on a bad config.
  HybridIk(const CtcrModel& model, IkConfig config = {},
           std::shared_ptr<const LookupTable> table = nullptr);
  /// `state` (nullable) is the FK warm start. It is left at the solve of the
  /// last iterate evaluated: the returned q's when converged; otherwise maybe
  /// another iterate than the returned (best) q, or cold (has_warm_start false)
  /// when an FK failure or a table jump came last.
  /// Unreachable targets: converged=false and the closest valid q found.
  IkResult Solve(const IkRequest& request, FkState* state) const;

  const IkConfig& config() const { return config_; }
  const CtcrModel& model() const { return model_; }

 private:
  CtcrModel model_;
  IkConfig config_;
  std::shared_ptr<const LookupTable> table_;
};

}  // namespace ctcr::robot
