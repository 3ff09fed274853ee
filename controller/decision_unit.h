#pragma once
// The four-state decision unit and its marker-depth logic. It sees no image:
// it decides from an Observation (what the vision found, summarised), so any
// segmenter, simulated or learned, drives it unchanged.
//
//   Homing --(at home, liquid seen)--> Move to Liquid --(above target)--> Suction Liquid
//   Suction: green ring visible + liquid around tip: move down;
//            only yellow visible: at depth, hold and suck;
//            yellow not visible: too deep, move up;
//            too few liquid pixels around the tip: region done -> Homing.
//   Homing --(at home, no liquid in N fresh frames)--> Finish Suction (final);
//   also when what is left cannot be sucked or located, or home is never reached.

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "controller/decision.h"

namespace ctcr::controller {

struct DecisionConfig {
  double move_step_mm = 2.0;            ///< Move to Liquid
  double suction_down_step_mm = 0.5;    ///< Suction Liquid, going down
  double suction_up_step_mm = 0.5;      ///< Suction Liquid, too deep
  double homing_lift_mm = 3.0;          ///< Homing: lift along "up" before the joint move home
  double hover_height_mm = 3.0;         ///< approach point above the liquid surface
  double arrive_tolerance_mm = 1.0;     ///< tip within this of the approach point: arrived
  double replan_distance_mm = 1.5;      ///< target moved more than this: re-planned
  int min_liquid_px_around_tip = 12;    ///< fewer: the local region is done
  /// Deeper than this below the local surface with the green ring still in view,
  /// the pool is shallower than the ring (or the tip is on the floor): hold.
  double max_depth_below_surface_mm = 2.5;
  int confirm_frames = 5;               ///< fresh no-liquid frames at home before Finish Suction
  int max_missing_frames = 15;          ///< consecutive missing/stale frames tolerated away from home
  int max_bad_frames = 10;              ///< consecutive invalid/implausible frames tolerated away from home
  int max_lost_marker_frames = 6;       ///< consecutive frames without rings tolerated in Suction
  int max_command_failures = 5;         ///< consecutive IK failures tolerated before homing
  int max_move_steps = 80;              ///< Move to Liquid steps, re-plans included, before the target counts as unreachable
  /// Move to Liquid steps in a row that bring the tip no closer to the approach
  /// point (by an eighth of move_step_mm) before the target counts as unreachable:
  /// IK that cannot get there leaves the tip circling 1.5-9 mm off, and waiting out
  /// max_move_steps cost 15 s a visit (coarse terrains with the wall film, README).
  int max_stuck_move_steps = 20;
  int max_wait_frames = 90;             ///< fresh frames to wait for a motion before acting anyway
  /// Motions in Homing that time out (max_wait_frames) away from home before Finish
  /// Suction: a plant that cannot get home (a joint stuck, readings off by more than the
  /// home tolerance) would otherwise be sent home until the time cap.
  int max_homing_timeouts = 3;
  /// Motions in Suction Liquid that time out in a row before the visit counts as failed
  /// and the tube goes home: a tip held by the phantom (its stages stall) would otherwise
  /// be sent down into the floor again until the time cap.
  int max_suction_timeouts = 2;
  /// Fresh frames in a row at home that see liquid whose depth is a hole before Finish
  /// Suction: the liquid cannot be located, and holding for its depth would never end.
  int max_depthless_home_frames = 90;
  /// Holding in Suction Liquid while the liquid around the tip stops shrinking
  /// for this many frames: the sink cannot reach it from here (tip on the
  /// floor, liquid behind a rim): the region counts as done.
  int max_stalled_hold_frames = 45;
  /// A stalled hold that did not drain the liquid around the tip first lifts
  /// the tip stall_lift_mm, and goes on lifting while the lifts help (a hold
  /// drains) or none has yet, this many times a visit, before the visit counts as
  /// stalled; after a lift the tip goes no deeper than it was lifted to. In a pool
  /// shallower than the green ring the marker rule drives the tip into the floor,
  /// where the sink's capture ball holds no liquid (Terrain Flat with the wall film:
  /// 1.3-2.6 mm deep, nothing removed while holding). 0: none.
  int stall_lifts = 0;
  double stall_lift_mm = 0.5;
  /// Visits to one place that end without clearing it (suction stalled, or the
  /// approach point unreachable) before the place is given up: the target
  /// selection skips it, and liquid left only there counts as none at home.
  /// Without it a few particles the sink cannot reach keep a trial to its cap.
  int max_failed_visits = 2;
  double give_up_radius_mm = 2.0;       ///< failed visits this close count as one place (mm)
  /// Visits in a row after which the liquid seen from home has not shrunk by
  /// min_progress_fraction of what was seen before the first visit end the
  /// suction: what is left cannot be sucked from where the tip gets (a wall film
  /// the camera sees red; Terrain Flat with the film: 1.0-1.6% of the fill, 2,800-3,300
  /// of the first view's 13,600-13,800 px, chased to the 150 s cap). 0: never.
  int max_visits_without_progress = 0;
  double min_progress_fraction = 0.02;
  /// A Suction Liquid visit that stops removing liquid, whatever it commands, fails
  /// (a failed visit at its target; lift, Homing). Progress is a new low of the
  /// liquid pixels around the tip by min_suction_progress_px, or of the liquid
  /// pixels in view by min_suction_progress_fraction of what the visit first saw
  /// (a pool wider than the tip window drains with the window full: Terrain Curved
  /// at 1 mm, 318 frames). Without it a tip in the floor went down and up every
  /// 0.1 s for 130 s to the time cap (Terrain Flat at 0.5 mm turned by an angle no
  /// plan had, issue 39), the hold-stall rule never firing as no hold lasted.
  /// Fresh frames of a visit without progress before it fails (0 = never). The
  /// longest such run in the coarse and 0.5 mm reference timelines is 143 frames
  /// (a tip held by the phantom, which max_suction_timeouts sends home first).
  int max_unproductive_suction_frames = 240;
  int min_suction_progress_px = 5;
  double min_suction_progress_fraction = 0.02;
  /// Command cycles since the visit's last progress before it fails: a step up
  /// after a step down (0 = never). The reference timelines have no step up in
  /// Suction Liquid at all; the loop of issue 39 made one every 0.1 s.
  int max_suction_cycles = 5;
  bool rehome_between_regions = true;   ///< paper: home after each region; false: go straight on

  template <class A>
  void Serialize(A& a) {
    a("move_step_mm", move_step_mm, 0.01, 50.0, "Step length in Move to Liquid (mm)");
    a("suction_down_step_mm", suction_down_step_mm, 0.01, 20.0,
      "Downward step in Suction Liquid while the green ring is visible (mm)");
    a("suction_up_step_mm", suction_up_step_mm, 0.01, 20.0,
      "Upward step in Suction Liquid when no ring is visible (mm)");
    a("homing_lift_mm", homing_lift_mm, 0.0, 50.0,
      "Lift before the joint-space move home, leaving the liquid (mm, 0 = none)");
    a("hover_height_mm", hover_height_mm, 0.0, 50.0,
      "Height of the approach point above the liquid surface (mm)");
    a("arrive_tolerance_mm", arrive_tolerance_mm, 0.01, 20.0,
      "Distance to the approach point at which the tip has arrived (mm)");
    a("replan_distance_mm", replan_distance_mm, 0.01, 100.0,
      "Target displacement that counts as the liquid having moved (mm)");
    a("min_liquid_px_around_tip", min_liquid_px_around_tip, 0, 1000000,
      "Liquid pixels around the tip below which the local region is done");
    a("max_depth_below_surface_mm", max_depth_below_surface_mm, 0.0, 50.0,
      "Deepest the tip is sent below the local liquid surface (mm)");
    a("confirm_frames", confirm_frames, 1, 10000,
      "Fresh frames without liquid, at home, before Finish Suction");
    a("max_missing_frames", max_missing_frames, 0, 100000,
      "Consecutive missing or stale frames tolerated before homing");
    a("max_bad_frames", max_bad_frames, 0, 100000,
      "Consecutive invalid or implausible frames tolerated before homing");
    a("max_lost_marker_frames", max_lost_marker_frames, 0, 100000,
      "Consecutive Suction frames with no ring visible before homing");
    a("max_command_failures", max_command_failures, 0, 100000,
      "Consecutive failed IK commands before homing");
    a("max_move_steps", max_move_steps, 1, 100000,
      "Move to Liquid steps (re-plans included) before the target is given up as unreachable");
    a("max_stuck_move_steps", max_stuck_move_steps, 1, 100000,
      "Move to Liquid steps in a row without getting closer before the target is given up as unreachable");
    a("max_wait_frames", max_wait_frames, 0, 100000,
      "Fresh frames to wait for the previous motion to finish before acting anyway");
    a("max_homing_timeouts", max_homing_timeouts, 1, 100000,
      "Motions that time out while homing, away from home, before Finish Suction (home not reached)");
    a("max_suction_timeouts", max_suction_timeouts, 1, 100000,
      "Motions in a row that time out in Suction Liquid before the visit fails and the tube goes home");
    a("max_depthless_home_frames", max_depthless_home_frames, 1, 100000,
      "Fresh frames in a row at home seeing liquid whose depth is a hole before Finish Suction");
    a("max_stalled_hold_frames", max_stalled_hold_frames, 1, 100000,
      "Suction holds without the liquid around the tip shrinking before the region counts as done");
    a("stall_lifts", stall_lifts, 0, 1000,
      "Lifts of stall_lift_mm a stalled hold makes, each capping the depth, before the visit "
      "counts as stalled (0 = none)");
    a("stall_lift_mm", stall_lift_mm, 0.01, 20.0,
      "Lift after a stalled hold; the tip then goes no deeper (mm)");
    a("max_failed_visits", max_failed_visits, 1, 100000,
      "Visits to one place ending stalled or unreachable before the place is given up");
    a("give_up_radius_mm", give_up_radius_mm, 0.01, 50.0,
      "Failed visits this close count as one place; given-up places are skipped (mm)");
    a("max_visits_without_progress", max_visits_without_progress, 0, 100000,
      "Visits in a row that leave the liquid seen from home no smaller before Finish Suction "
      "(0 = never)");
    a("min_progress_fraction", min_progress_fraction, 0.0, 1.0,
      "Shrinkage of the liquid seen from home that counts as progress (fraction of the first "
      "view)");
    a("max_unproductive_suction_frames", max_unproductive_suction_frames, 0, 1000000,
      "Fresh frames of a Suction Liquid visit, whatever it commands, in which the liquid "
      "around the tip and in view reach no new low before the visit fails (0 = never)");
    a("min_suction_progress_px", min_suction_progress_px, 1, 1000000,
      "New low of the liquid pixels around the tip that counts as a visit's progress (px)");
    a("min_suction_progress_fraction", min_suction_progress_fraction, 0.0, 1.0,
      "New low of the liquid pixels in view that counts as a visit's progress (fraction of "
      "what the visit first saw)");
    a("max_suction_cycles", max_suction_cycles, 0, 100000,
      "Steps up after a step down in a Suction Liquid visit since its last progress before "
      "it fails (0 = never)");
    a("rehome_between_regions", rehome_between_regions,
      "Go home after each region (paper); false: lift and go straight to the next region");
  }
};

/// What the decision unit is told about one Step call.
struct Observation {
  FrameStatus frame_status = FrameStatus::kMissing;
  std::string frame_problem;
  bool motion_done = true;   ///< the joints reached the previous targets
  bool at_home = false;      ///< the joints are at the home joints
  // Liquid (from the fresh frame).
  bool liquid_found = false;
  bool target_has_depth = false;
  Eigen::Vector3d p_B_target = Eigen::Vector3d::Zero();  ///< m
  /// The current target is behind the robot in the image (BloodDetection::target_hidden).
  bool target_hidden = false;
  int excluded_regions = 0;  ///< liquid regions skipped because their place was given up
  int liquid_px = 0;         ///< liquid pixels in the frame, given-up places included
  // Tip.
  bool green_visible = false;
  bool yellow_visible = false;
  Eigen::Vector3d p_B_tip = Eigen::Vector3d::Zero();  ///< best estimate, m
  int liquid_px_around_tip = 0;
  bool local_surface_found = false;  ///< liquid around the tip has depth
  Eigen::Vector3d p_B_local_surface = Eigen::Vector3d::Zero();  ///< liquid surface at the tip, m
  Eigen::Vector3d down_B = Eigen::Vector3d::UnitZ();  ///< unit "down" (into the liquid) in B
};

/// The changing part of the decision unit.
struct DecisionMemory {
  ControlState state = ControlState::kHoming;
  bool have_target = false;
  Eigen::Vector3d p_B_target = Eigen::Vector3d::Zero();  ///< current target surface point, m
  int confirm_count = 0;       ///< fresh no-liquid frames at home
  int depthless_streak = 0;    ///< fresh frames at home seeing liquid without depth
  int homing_timeouts = 0;     ///< this Homing's motions that timed out away from home
  int missing_streak = 0;
  int bad_streak = 0;
  int lost_marker_streak = 0;
  int command_failure_streak = 0;
  int wait_streak = 0;
  int stalled_hold_streak = 0; ///< Suction holds since the liquid around the tip last shrank
  int hold_best_px = 0;        ///< fewest liquid px around the tip during those holds
  int hold_start_px = 0;       ///< liquid px around the tip when those holds began
  bool visit_drained = false;  ///< a stalled hold of this Suction visit had drained its pool
  int stall_lifts_done = 0;    ///< this Suction visit's lifts after stalled holds
  /// m, the deepest the tip may go along down_B (down_B . p_B_tip) after a stall
  /// lift; meaningful once stall_lifts_done > 0.
  double max_tip_down_m = 0.0;
  int move_steps = 0;
  /// m, the closest the tip came to the approach point since the last progress
  /// (infinity: a new target, not measured yet), and the steps since.
  double move_best_m = std::numeric_limits<double>::infinity();
  int move_stuck_steps = 0;
  /// This Suction visit has seen at least min_liquid_px_around_tip around the tip.
  /// A visit that never has, and ends "done", failed: the liquid seen from home is
  /// not where the tip can get (hidden by the tube, or on a wall it cannot reach).
  bool visit_reached_liquid = false;
  /// The last Move to Liquid frame found the target behind the robot
  /// (Observation::target_hidden); read by the Suction visit that follows.
  bool target_hidden = false;
  int hidden_descent_steps = 0;  ///< this visit's steps down to a hidden target's surface
  bool home_commanded = false; ///< the last motion command was go-home
  /// This Suction visit's progress (max_unproductive_suction_frames): the fewest
  /// liquid px around the tip and in view so far (-1: not yet seen), the px in view
  /// its first fresh frame saw, its fresh frames since the last new low, its steps
  /// up after a step down since then, and the last step's direction along down_B
  /// (+1 down, -1 up, 0 none yet).
  int visit_best_tip_px = -1;
  int visit_best_liquid_px = -1;
  int visit_first_liquid_px = -1;
  int visit_unproductive_frames = 0;
  int visit_cycles = 0;
  int visit_last_step_sign = 0;
  std::vector<Eigen::Vector3d> failed_visits_B;  ///< targets of visits that failed, m
  std::vector<Eigen::Vector3d> given_up_B;       ///< places given up (TargetExclusion), m
  /// Liquid px seen from home at the start of the first visit and the fewest at
  /// the start of one (both -1 until the first), and the visits since that
  /// brought it no lower (max_visits_without_progress).
  int home_first_liquid_px = -1;
  int home_best_liquid_px = -1;
  int visits_without_progress = 0;
  // Counters for the trial record (never reset).
  int actions = 0;             ///< kStep and kGoHome commands issued
  int homing_count = 0;        ///< entries into Homing after the start
  int replans = 0;
  int motion_timeouts = 0;
  int suction_timeouts = 0;  ///< in a row, in this Suction Liquid visit (max_suction_timeouts)
  /// Suction visits ended by max_unproductive_suction_frames or max_suction_cycles.
  int unproductive_visits = 0;
};

struct DecisionOutput {
  ControlState state = ControlState::kHoming;  ///< after the decision
  Command command;
  std::string reason;
};

/// One decision. Deterministic: the same config, observation and memory
/// always give the same output and memory.
DecisionOutput Decide(const DecisionConfig& config, const Observation& obs, DecisionMemory& memory);

/// Whether Decide, given this memory, may enter kFinishSuction. Only Homing finishes: at
/// home on the confirm_frames-th fresh frame without liquid in a row, after
/// max_visits_without_progress visits, or on the max_depthless_home_frames-th frame in a
/// row seeing liquid without depth; away from home on its max_homing_timeouts-th motion
/// timeout. Before that a caller may run on while the decision
/// is made (experiments/trial_loop.cpp steps the world meanwhile).
bool MayFinish(const DecisionConfig& config, const DecisionMemory& memory);

/// Tells the unit that the command it issued could not be turned into joint
/// targets (IK failed); may send it home. Returns the reason to report.
std::string NoteCommandFailure(const DecisionConfig& config, DecisionMemory& memory);
/// Tells the unit that its command became joint targets.
void NoteCommandSuccess(DecisionMemory& memory);

}  // namespace ctcr::controller
