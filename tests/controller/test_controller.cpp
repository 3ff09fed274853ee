// The Controller closed over a scripted world: painted frames of the tip (at
// the nominal model's FK of the commanded joints, a perfect plant) and a
// liquid disc that shrinks while the tip sucks. Drives every state
// transition end to end, and feeds the bad inputs the controller must survive.
#include "controller/controller.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "robot/joint_limits.h"
#include "robot/kinematics.h"
#include "synthetic_frames.h"

namespace ctcr::controller {
namespace {

using testing::LiquidDisc;
using testing::Paint;
using testing::SyntheticScene;

/// A tiny world: plant = nominal model, joints reach their targets at once.
struct World {
  robot::CtcrModel model;
  SyntheticScene scene;
  robot::Joints q;
  double t_s = 0.0;
  double suck_rate_m_per_frame = 0.4e-3;  ///< disc radius lost per frame with the tip in it
  double min_radius_m = 0.8e-3;           ///< smaller discs are gone (still >= min_region_px when present)

  World() : q(model.Home()) {}

  robot::FkResult Fk() const { return robot::SolveFk(model, q, nullptr); }

  /// Paints the current frame and advances time by one camera period.
  testing::SyntheticFrame Frame() {
    const robot::FkResult fk = Fk();
    scene.tool.present = true;
    scene.tool.p_B_tip = fk.X_B_tip.translation();
    scene.tool.tangent_B = fk.X_B_tip.linear().col(2);
    t_s += 1.0 / 30.0;
    return Paint(scene, t_s);
  }

  /// Liquid under the tip drains while the tip is below its surface.
  void Suck() {
    const Eigen::Vector3d p = Fk().X_B_tip.translation();
    for (auto it = scene.liquid.begin(); it != scene.liquid.end();) {
      const double lateral = std::hypot(p.y() - it->y_m, p.z() - it->z_m);
      if (p.x() > it->surface_x_m && lateral < it->radius_m) it->radius_m -= suck_rate_m_per_frame;
      if (it->radius_m < min_radius_m) it = scene.liquid.erase(it); else ++it;
    }
  }
};

ControllerConfig TestConfig() {
  ControllerConfig c;
  c.decision.confirm_frames = 3;
  return c;
}

void ExpectValid(const robot::CtcrModel& model, const Decision& d) {
  ASSERT_TRUE(d.q_target.allFinite());
  EXPECT_TRUE(robot::IsValid(model, d.q_target)) << d.reason;
}

/// Runs closed-loop until Finish Suction or max_steps; returns the decisions.
std::vector<Decision> RunClosedLoop(Controller& ctrl, World& w, int max_steps) {
  std::vector<Decision> out;
  for (int i = 0; i < max_steps && !ctrl.finished(); ++i) {
    const auto f = w.Frame();
    Decision d = ctrl.Step(&f.frame, w.q);
    if (std::getenv("CTCR_TRACE"))
      std::printf("%3d %-15s %-8s tip=%s around=%d g=%d y=%d | %s\n", i, ToString(d.state),
                  ToString(d.command.kind), d.detections.tip_source.c_str(),
                  d.detections.liquid_px_around_tip, d.detections.green_px, d.detections.yellow_px,
                  d.reason.c_str());
    w.q = d.q_target;
    w.Suck();
    out.push_back(std::move(d));
  }
  return out;
}

TEST(Controller, ScriptedSequenceVisitsEveryTransition) {
  World w;
  const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
  // A pool 3.5 mm below the home tip and 4 mm ahead of it.
  w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.004, 0.004, p_home.x() + 0.0035, true});
  Controller ctrl(TestConfig(), w.scene.calib, w.model);
  const std::vector<Decision> ds = RunClosedLoop(ctrl, w, 400);

  std::set<std::pair<ControlState, ControlState>> transitions;
  std::set<std::string> suction_actions;
  for (const Decision& d : ds) {
    ExpectValid(w.model, d);
    if (d.previous_state != d.state) transitions.insert({d.previous_state, d.state});
    if (d.state == ControlState::kSuctionLiquid && d.previous_state == ControlState::kSuctionLiquid)
      suction_actions.insert(d.reason.substr(0, 20));
  }
  using S = ControlState;
  EXPECT_TRUE(transitions.count({S::kHoming, S::kMoveToLiquid}));
  EXPECT_TRUE(transitions.count({S::kMoveToLiquid, S::kSuctionLiquid}));
  EXPECT_TRUE(transitions.count({S::kSuctionLiquid, S::kHoming}));
  EXPECT_TRUE(transitions.count({S::kHoming, S::kFinishSuction}));
  EXPECT_TRUE(ctrl.finished()) << (ds.empty() ? "" : ds.back().reason);
  EXPECT_TRUE(w.scene.liquid.empty()) << "finished only once the liquid is gone";
  // In Suction both halves of the marker logic occurred: down while green is
  // visible, hold once only yellow is.
  bool moved_down = false, held = false;
  for (const Decision& d : ds) {
    if (d.previous_state != S::kSuctionLiquid || d.state != S::kSuctionLiquid) continue;
    moved_down |= d.command.kind == CommandKind::kStep && d.detections.green_visible;
    held |= d.command.kind == CommandKind::kHold && !d.detections.green_visible &&
            d.detections.yellow_visible;
  }
  EXPECT_TRUE(moved_down);
  EXPECT_TRUE(held);
  // The last confirm_frames decisions saw no liquid at home.
  ASSERT_GE(ds.size(), 3u);
  for (std::size_t i = ds.size() - 3; i < ds.size(); ++i) {
    EXPECT_EQ(ds[i].detections.frame_status, FrameStatus::kFresh);
    EXPECT_FALSE(ds[i].detections.liquid_found);
  }
  EXPECT_EQ(ctrl.status().ik_failures, 0);
}

/// Runs until the controller reaches `state` (or fails the test).
void RunUntil(Controller& ctrl, World& w, ControlState state, int max_steps = 200) {
  for (int i = 0; i < max_steps; ++i) {
    const auto f = w.Frame();
    const Decision d = ctrl.Step(&f.frame, w.q);
    w.q = d.q_target;
    if (d.state == state) return;
  }
  FAIL() << "never reached " << ToString(state);
}

// A plant whose stages stall (the tube held by the phantom) stops short of the
// target: once the wait times out, the controller goes on from the measured
// joints (a hold there, or a new step from them), not waiting on that target
// again.
TEST(Controller, AMotionThatStopsShortIsDroppedForTheMeasuredJoints) {
  World w;
  const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
  w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.004, 0.004, p_home.x() + 0.0035, true});
  ControllerConfig cfg = TestConfig();
  cfg.decision.max_wait_frames = 5;
  Controller ctrl(cfg, w.scene.calib, w.model);
  RunUntil(ctrl, w, ControlState::kMoveToLiquid);
  int waits = 0;
  robot::Joints q_stalled = w.q;
  Decision d;
  for (int i = 0; i < 40; ++i) {
    const auto f = w.Frame();
    d = ctrl.Step(&f.frame, w.q);
    if (d.reason.find("waiting for the previous motion") == std::string::npos && i > 0) break;
    ++waits;
    if (i == 0) q_stalled = w.q = 0.5 * (w.q + d.q_target);  // half way, then stuck
  }
  EXPECT_EQ(waits, cfg.decision.max_wait_frames + 1);  // the first decision's command, then the waits
  if (d.command.kind == CommandKind::kHold) {
    EXPECT_EQ(d.q_target, q_stalled) << d.reason;
    EXPECT_NE(d.reason.find("stopped short of the target"), std::string::npos) << d.reason;
  } else {
    EXPECT_EQ(d.command.kind, CommandKind::kStep) << d.reason;
  }
  w.q = d.q_target;  // the plant follows again
  const auto f = w.Frame();
  const Decision next = ctrl.Step(&f.frame, w.q);
  EXPECT_EQ(next.reason.find("waiting for the previous motion"), std::string::npos) << next.reason;
}

TEST(Controller, TooDeepMovesUp) {
  World w;
  const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
  w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.004, 0.006, p_home.x() + 0.0035, true});
  Controller ctrl(TestConfig(), w.scene.calib, w.model);
  RunUntil(ctrl, w, ControlState::kSuctionLiquid);
  // The pool rises over both rings.
  w.scene.liquid[0].surface_x_m = w.Fk().X_B_tip.translation().x() - 0.004;
  const auto f = w.Frame();
  const Decision d = ctrl.Step(&f.frame, w.q);
  EXPECT_FALSE(d.detections.green_visible);
  EXPECT_FALSE(d.detections.yellow_visible);
  EXPECT_EQ(d.state, ControlState::kSuctionLiquid);
  ASSERT_EQ(d.command.kind, CommandKind::kStep);
  EXPECT_LT(d.command.direction_B.dot(ctrl.down_B()), -0.99) << d.reason;
  // The commanded joints raise the nominal tip.
  robot::FkState st;
  const double up_m = (w.Fk().X_B_tip.translation() -
                       robot::SolveFk(w.model, d.q_target, &st).X_B_tip.translation())
                          .dot(ctrl.down_B());
  EXPECT_NEAR(up_m, ctrl.config().decision.suction_up_step_mm * 1e-3,
              ctrl.config().max_ik_residual_mm * 1e-3);
}

TEST(Controller, ReplansWhenLiquidMoves) {
  World w;
  const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
  // Far enough that Move to Liquid takes several steps.
  w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.010, 0.004, p_home.x() + 0.003, true});
  Controller ctrl(TestConfig(), w.scene.calib, w.model);
  RunUntil(ctrl, w, ControlState::kMoveToLiquid);
  w.scene.liquid[0].z_m += 0.003;
  const auto f = w.Frame();
  const Decision d = ctrl.Step(&f.frame, w.q);
  EXPECT_NE(d.reason.find("re-planned"), std::string::npos) << d.reason;
  EXPECT_EQ(ctrl.memory().replans, 1);
}

TEST(Controller, OnTheWayTheTargetPoolStaysTheTargetWhenAnotherGrowsLarger) {
  for (const int keep_px : {8, 0}) {
    World w;
    const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
    // Far enough that Move to Liquid takes several steps.
    w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.010, 0.003, p_home.x() + 0.003, true});
    ControllerConfig c = TestConfig();
    c.blood.keep_target_radius_px = keep_px;
    Controller ctrl(c, w.scene.calib, w.model);
    RunUntil(ctrl, w, ControlState::kMoveToLiquid);
    const Eigen::Vector3d p_B_first = ctrl.memory().p_B_target;
    // A second, larger pool appears 8 mm to the side.
    w.scene.liquid.push_back(LiquidDisc{0.008, p_home.z() - 0.010, 0.005, p_home.x() + 0.003, true});
    const auto f = w.Frame();
    const Decision d = ctrl.Step(&f.frame, w.q);
    EXPECT_EQ(d.detections.region_count, 2);
    EXPECT_EQ(d.state, ControlState::kMoveToLiquid) << d.reason;
    const double moved_m = (ctrl.memory().p_B_target - p_B_first).norm();
    if (keep_px > 0) {
      EXPECT_LT(moved_m, 1e-3) << d.reason;  // still the first pool
      EXPECT_EQ(ctrl.memory().replans, 0);
    } else {
      EXPECT_GT(moved_m, 5e-3) << d.reason;  // the largest: the new pool
      EXPECT_EQ(ctrl.memory().replans, 1);
    }
  }
}

class BadInput : public ::testing::Test {
 protected:
  World w;
  Controller ctrl{TestConfig(), w.scene.calib, w.model};
  Decision last;

  void SetUp() override {
    const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
    w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.004, 0.006, p_home.x() + 0.0035, true});
    RunUntil(ctrl, w, ControlState::kSuctionLiquid);
    const auto f = w.Frame();
    last = ctrl.Step(&f.frame, w.q);
    w.q = last.q_target;
  }
  /// A bad input must give a hold on the previous targets, or (after the
  /// tolerated count) homing, and never joints outside the limits.
  void ExpectSafeHold(const Decision& d, FrameStatus status) {
    ExpectValid(w.model, d);
    EXPECT_EQ(d.detections.frame_status, status);
    EXPECT_EQ(d.command.kind, CommandKind::kHold) << d.reason;
    EXPECT_EQ(d.q_target, last.q_target);
    EXPECT_EQ(d.state, ControlState::kSuctionLiquid);
  }
};

TEST_F(BadInput, MissingFrameHoldsThenHomes) {
  const int n = ctrl.config().decision.max_missing_frames;
  for (int i = 0; i < n; ++i) ExpectSafeHold(ctrl.Step(nullptr, w.q), FrameStatus::kMissing);
  const Decision d = ctrl.Step(nullptr, w.q);
  ExpectValid(w.model, d);
  EXPECT_EQ(d.state, ControlState::kHoming) << d.reason;
  EXPECT_EQ(ctrl.status().missing_frames, n + 1);
}

TEST_F(BadInput, StaleStampHolds) {
  auto f = w.Frame();
  f.frame.stamp_s = last.stamp_s;  // same stamp as the last used frame
  ExpectSafeHold(ctrl.Step(&f.frame, w.q), FrameStatus::kStale);
  f.frame.stamp_s = last.stamp_s - 1.0;
  ExpectSafeHold(ctrl.Step(&f.frame, w.q), FrameStatus::kStale);
  EXPECT_EQ(ctrl.status().stale_frames, 2);
}

TEST_F(BadInput, WrongSizeOrEmptyFrameHolds) {
  Frame empty;
  empty.stamp_s = 1e3;
  ExpectSafeHold(ctrl.Step(&empty, w.q), FrameStatus::kInvalid);
  auto f = w.Frame();
  f.frame.depth_m.resize(10);
  ExpectSafeHold(ctrl.Step(&f.frame, w.q), FrameStatus::kInvalid);
}

TEST_F(BadInput, AllRedFrameIsImplausible) {
  auto f = w.Frame();
  for (std::size_t i = 0; i < f.frame.rgb.size(); i += 3)
    std::copy(testing::kLiquidRgb, testing::kLiquidRgb + 3, f.frame.rgb.begin() + i);
  const Decision d = ctrl.Step(&f.frame, w.q);
  ExpectSafeHold(d, FrameStatus::kImplausible);
  EXPECT_NE(d.detections.frame_problem.find("liquid covers"), std::string::npos);
}

TEST_F(BadInput, BlackFrameIsImplausible) {
  auto f = w.Frame();
  std::fill(f.frame.rgb.begin(), f.frame.rgb.end(), 0);
  ExpectSafeHold(ctrl.Step(&f.frame, w.q), FrameStatus::kImplausible);
  auto g = w.Frame();
  std::fill(g.frame.depth_m.begin(), g.frame.depth_m.end(), 0.0f);
  ExpectSafeHold(ctrl.Step(&g.frame, w.q), FrameStatus::kImplausible);
}

TEST_F(BadInput, RepeatedImplausibleFramesSendHome) {
  const int n = ctrl.config().decision.max_bad_frames;
  for (int i = 0; i <= n; ++i) {
    auto f = w.Frame();
    std::fill(f.frame.rgb.begin(), f.frame.rgb.end(), 0);
    const Decision d = ctrl.Step(&f.frame, w.q);
    ExpectValid(w.model, d);
    if (i < n) EXPECT_EQ(d.state, ControlState::kSuctionLiquid);
    else EXPECT_EQ(d.state, ControlState::kHoming);
  }
}

TEST_F(BadInput, NonFiniteJointsHold) {
  robot::Joints q = w.q;
  q[3] = std::numeric_limits<double>::quiet_NaN();
  const auto f = w.Frame();
  const Decision d = ctrl.Step(&f.frame, q);
  ExpectValid(w.model, d);
  EXPECT_EQ(d.q_target, last.q_target);
  EXPECT_EQ(ctrl.status().invalid_joint_readings, 1);
}

TEST_F(BadInput, JointsOutsideLimitsStillGiveValidTargets) {
  robot::Joints q = w.q;
  q[5] = 0.01;  // beta_outer > 0 is outside the limits
  const auto f = w.Frame();
  ExpectValid(w.model, ctrl.Step(&f.frame, q));
}

TEST_F(BadInput, LostMarkersMoveUpThenHome) {
  // Rings hidden (e.g. occluded) while liquid stays around the tip.
  const int n = ctrl.config().decision.max_lost_marker_frames;
  ControlState s = ControlState::kSuctionLiquid;
  for (int i = 0; i <= n + 1 && s == ControlState::kSuctionLiquid; ++i) {
    auto f = w.Frame();
    for (std::size_t k = 0; k < f.green.data.size(); ++k)
      if (f.green.data[k] || f.yellow.data[k])
        std::copy(testing::kTubeRgb, testing::kTubeRgb + 3, f.frame.rgb.begin() + 3 * k);
    const Decision d = ctrl.Step(&f.frame, w.q);
    ExpectValid(w.model, d);
    w.q = d.q_target;
    s = d.state;
  }
  EXPECT_EQ(s, ControlState::kHoming);
}

TEST(Controller, DepthlessLiquidAtHomeWaits) {
  World w;
  const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
  w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.004, 0.004, p_home.x() + 0.0035, false});
  Controller ctrl(TestConfig(), w.scene.calib, w.model);
  for (int i = 0; i < 10; ++i) {
    const auto f = w.Frame();
    const Decision d = ctrl.Step(&f.frame, w.q);
    EXPECT_EQ(d.state, ControlState::kHoming);
    EXPECT_EQ(d.command.kind, CommandKind::kHold);
    EXPECT_TRUE(d.detections.liquid_found);
    EXPECT_FALSE(d.detections.target_has_depth);
  }
  EXPECT_FALSE(ctrl.finished()) << "unlifted liquid is still liquid";
}

// An FK of the joint readings that does not converge is no pose: the controller keeps
// the last converged tip as the model's, and measures no vision offset against it.
TEST(Controller, AnUnconvergedFkKeepsTheLastConvergedTip) {
  robot::FkOptions fk;
  fk.max_newton_iterations = 1;  // one Newton step: enough only where nothing twists
  fk.residual_tol_per_m = 1e-15;
  const robot::CtcrModel model(robot::TubeSet{}, fk);
  const robot::Joints q_home = model.Home();
  robot::Joints q_twisted = q_home;
  q_twisted(0) += 1.5;  // the inner tube turned 1.5 rad against the others
  ASSERT_TRUE(robot::SolveFk(model, q_home, nullptr).converged);
  const robot::FkResult twisted = robot::SolveFk(model, q_twisted, nullptr);
  ASSERT_FALSE(twisted.converged) << "the test needs joints whose FK fails";
  const SyntheticScene scene;
  Controller ctrl(TestConfig(), scene.calib, model);
  const Decision at_home = ctrl.Step(nullptr, q_home);
  ASSERT_EQ(ctrl.status().fk_failures, 0);
  ASSERT_GT((twisted.X_B_tip.translation() - at_home.detections.p_B_tip_model).norm(), 1e-6)
      << "the unconverged pose must differ for the test to tell";
  const Decision d = ctrl.Step(nullptr, q_twisted);
  EXPECT_EQ(ctrl.status().fk_failures, 1);
  EXPECT_EQ(d.detections.p_B_tip_model, at_home.detections.p_B_tip_model);
}

TEST(Controller, BadConstructionArgumentsThrow) {
  const robot::CtcrModel model;
  CameraCalibration calib = testing::TestCalibration();
  calib.fx = 0.0;
  // Named defaults, not ControllerConfig{} temporaries: GCC 12 warned that a temporary's
  // defaulted string may be used uninitialized (a false positive).
  const ControllerConfig defaults;
  EXPECT_THROW(Controller(defaults, calib, model), std::invalid_argument);
  calib = testing::TestCalibration();
  calib.X_B_camera.linear() *= 2.0;
  EXPECT_THROW(Controller(defaults, calib, model), std::invalid_argument);
  ControllerConfig c;
  c.home_from_model = false;
  c.home_beta_mm = {-10.0, -20.0, 0.0};  // inner ahead of middle: invalid ordering
  EXPECT_THROW(Controller(c, testing::TestCalibration(), model), std::invalid_argument);
  c = defaults;
  c.down_axis = "base_vector";
  c.down_B = {0.0, 0.0, 0.0};
  EXPECT_THROW(Controller(c, testing::TestCalibration(), model), std::invalid_argument);
}

TEST(Controller, SameInputsSameDecisions) {
  auto run = [] {
    World w;
    const Eigen::Vector3d p_home = w.Fk().X_B_tip.translation();
    w.scene.liquid.push_back(LiquidDisc{0.0, p_home.z() - 0.004, 0.004, p_home.x() + 0.0035, true});
    Controller ctrl(TestConfig(), w.scene.calib, w.model);
    return RunClosedLoop(ctrl, w, 40);
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].q_target, b[i].q_target) << i;
    EXPECT_EQ(a[i].reason, b[i].reason) << i;
  }
}

}  // namespace
}  // namespace ctcr::controller
