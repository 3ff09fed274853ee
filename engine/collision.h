#pragma once
// Collision between the tube body (a chain of capsules along the backbone) and
// the phantom (its triangle mesh as an FCL bounding-volume hierarchy). FCL
// stays inside collision.cpp; this header holds only Eigen and std types.
//
// Per check: in contact or not, penetration depth, contact point, arc length
// and tube of the deepest contact, and the minimum clearance when not in
// contact.
//
// Who computes what, and why:
//  - contact or not: FCL capsule-versus-mesh collision (the same mesh Bullet
//    and the renderer use), or the phantom's SDF saying the capsule axis lies
//    inside the solid (a capsule wholly embedded touches no triangle);
//  - depth, contact point, s: from the phantom's exact SDF along the capsule
//    axis (depth = r - min SDF). FCL's per-triangle EPA depth measures how far
//    a thin triangle must move to leave the capsule, not the depth into the
//    solid: for a 0.5 mm press into the top face it reported 2.5-4 mm;
//  - clearance: FCL distance only. FCL 0.7's nearest points for
//    shape-versus-mesh come back in the wrong order/frame, so they are unused.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "scenes/phantom.h"
#include "scenes/triangle_mesh.h"

namespace ctcr::engine {

/// Which tube a capsule belongs to (the outermost tube present at that s).
/// The engine maps ctcr::robot's tube indices onto this.
enum class CollisionTube { kInner, kMiddle, kOuter };
std::string ToString(CollisionTube tube);

/// One capsule of the tube body, world frame.
struct TubeCapsule {
  Eigen::Vector3d p_W_a = Eigen::Vector3d::Zero();  ///< m, end at arc length s0
  Eigen::Vector3d p_W_b = Eigen::Vector3d::Zero();  ///< m, end at arc length s1
  double radius_m = 0.0;                            ///< m
  CollisionTube tube = CollisionTube::kOuter;
  double s0_m = 0.0;  ///< m, arc length at p_W_a
  double s1_m = 0.0;  ///< m, arc length at p_W_b
};

struct CollisionRequest {
  bool compute_clearance = true;  ///< run FCL distance queries when no capsule touches
  /// > 0: also list every capsule whose axis comes within this of the surface
  /// (CollisionResult::near), touching or not, for the contact solver. m.
  double contact_margin_m = 0.0;
  /// Sampling step of the SDF along a capsule axis, as a fraction of its radius,
  /// before a golden-section refinement around the best sample.
  double axis_sample_radii = 0.25;
};

/// Signed distance of the phantom in its own frame P, m (negative in the solid).
using PhantomSdf = std::function<double(const Eigen::Vector3d& p_P)>;

/// One capsule in contact.
struct CapsuleContact {
  int capsule_index = -1;
  CollisionTube tube = CollisionTube::kOuter;
  double penetration_m = 0.0;  ///< m, >= 0: radius minus the least SDF on the axis
  /// m, phantom surface point nearest the deepest axis point (world frame)
  Eigen::Vector3d p_W_contact = Eigen::Vector3d::Zero();
  double s_m = 0.0;  ///< m, arc length of the deepest axis point
  /// N, the contact force the phantom exerts on this capsule (0 without contact forces)
  double force_N = 0.0;
};

/// A capsule within CollisionRequest::contact_margin_m of the surface, from the SDF.
struct CapsuleProximity {
  int capsule_index = -1;
  CollisionTube tube = CollisionTube::kOuter;
  double s_m = 0.0;    ///< m, arc length of the axis point nearest the surface
  double gap_m = 0.0;  ///< m, SDF there minus the radius (< 0: penetrating)
  Eigen::Vector3d p_W_axis = Eigen::Vector3d::Zero();  ///< m, that axis point
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();      ///< outward surface normal there
};

struct CollisionResult {
  bool in_contact = false;
  /// Deepest contact (valid when in_contact).
  CapsuleContact deepest;
  /// Every capsule in contact, in capsule order.
  std::vector<CapsuleContact> contacts;
  /// Every capsule within the request's contact margin, in capsule order.
  std::vector<CapsuleProximity> near;
  /// m, least distance between body and phantom when not in contact; 0 in
  /// contact; +inf when clearance was not requested or the body is empty.
  double min_clearance_m = std::numeric_limits<double>::infinity();
  int clearance_capsule_index = -1;  ///< capsule attaining min_clearance_m
};

/// The phantom as an FCL collision object. Build once from the mesh; move it
/// with SetPose each step.
class PhantomCollider {
 public:
  /// `mesh_P`: the phantom surface in its own frame P, m; `sdf_P` its signed
  /// distance in the same frame (a test may hand-build both).
  /// @throws std::invalid_argument if the mesh is empty or sdf_P is null.
  PhantomCollider(const scenes::TriangleMesh& mesh_P, PhantomSdf sdf_P);
  /// From a phantom: its Mesh(mesh_cell_m) and its SignedDistance (the
  /// phantom is copied, so it need not outlive the collider).
  PhantomCollider(const scenes::Phantom& phantom, double mesh_cell_m);
  ~PhantomCollider();
  PhantomCollider(PhantomCollider&&) noexcept;
  PhantomCollider& operator=(PhantomCollider&&) noexcept;
  PhantomCollider(const PhantomCollider&) = delete;
  PhantomCollider& operator=(const PhantomCollider&) = delete;

  /// Pose of the phantom frame P in the world, X_W_phantom.
  void SetPose(const Eigen::Isometry3d& X_W_phantom);
  const Eigen::Isometry3d& pose() const { return X_W_phantom_; }
  /// The phantom's signed distance at a point of its frame P, m.
  double SignedDistanceP(const Eigen::Vector3d& p_P) const { return sdf_P_(p_P); }

  /// Checks every capsule against the phantom. Capsules of zero length are
  /// treated as spheres.
  CollisionResult Check(const std::vector<TubeCapsule>& body,
                        const CollisionRequest& request = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PhantomSdf sdf_P_;
  Eigen::Isometry3d X_W_phantom_ = Eigen::Isometry3d::Identity();
};

/// One contact event: consecutive steps in which a tube touches the phantom.
struct ContactEvent {
  CollisionTube tube = CollisionTube::kOuter;
  double start_s = 0.0;     ///< s, sim time of the first step in contact
  double end_s = 0.0;       ///< s, sim time of the last step in contact
  double duration_s = 0.0;  ///< s, end - start (+ one step: see ContactEventLog)
  int steps = 0;
  double max_depth_m = 0.0;  ///< m
  Eigen::Vector3d p_W_max = Eigen::Vector3d::Zero();  ///< m, contact point at max depth
  double s_at_max_m = 0.0;   ///< m, arc length at max depth
  double peak_force_N = 0.0;  ///< N, largest contact force on the tube in one step (summed over its capsules)
  double impulse_N_s = 0.0;   ///< N s, that force summed over the event's steps times dt
};

/// Groups per-step results into events, per tube: an event opens on the first
/// step a tube is in contact and closes on the first step it is not.
class ContactEventLog {
 public:
  /// `dt_s`: the world's fixed step, s; an event's duration counts whole steps
  /// (steps * dt), so a one-step touch lasts dt, not 0.
  explicit ContactEventLog(double dt_s);
  /// Adds the result of the step at sim time t_s (strictly increasing).
  /// @throws std::invalid_argument if t_s does not increase.
  void Add(double t_s, const CollisionResult& result);
  /// Closes open events (call at the end of a trial).
  void Finish();
  /// Closed events, in order of closing then tube.
  const std::vector<ContactEvent>& events() const { return events_; }
  /// Number of events currently open.
  int open_count() const;
  /// CSV: tube,start_s,end_s,duration_s,steps,max_depth_mm,x_mm,y_mm,z_mm,s_mm,peak_force_N,impulse_N_s
  std::string ToCsv() const;
  /// @throws std::invalid_argument if the file cannot be written.
  void WriteCsv(const std::string& path) const;

 private:
  static constexpr int kTubes = 3;
  double dt_s_;
  double last_t_s_ = -std::numeric_limits<double>::infinity();
  bool open_[kTubes] = {false, false, false};
  ContactEvent current_[kTubes];
  std::vector<ContactEvent> events_;
};

}  // namespace ctcr::engine
