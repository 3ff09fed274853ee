#pragma once
// The tube body: a chain of capsules along the backbone, radius of the
// outermost tube present, rebuilt from forward kinematics every step. One
// description feeds the fluid (moving boundary), FCL (collision) and the
// renderer.

#include <Eigen/Geometry>
#include <vector>

#include "engine/collision.h"
#include "engine/render/render_types.h"
#include "fluid/boundary.h"
#include "robot/kinematics.h"

namespace ctcr::engine {

struct TubeBodyState {
  std::vector<Eigen::Vector3d> p_W;  ///< backbone points, base -> tip, m
  std::vector<double> s_m;           ///< arc length of each point, m
  std::vector<double> radius_m;      ///< per segment (p_W[i] -> p_W[i+1]), m
  std::vector<robot::TubeId> tube;   ///< per segment, outermost tube present
};

/// The body in the world from a backbone in the base frame. A segment takes
/// the radius and tube of its distal point, so the step at a tube end falls
/// at the sample where the outer tube ends.
TubeBodyState MakeTubeBody(const std::vector<robot::BackbonePoint>& backbone,
                           const Eigen::Isometry3d& X_W_B);

/// FCL capsules.
std::vector<TubeCapsule> CollisionCapsules(const TubeBodyState& body);

/// Fluid capsules with per-capsule velocity from the previous body (same
/// segment count) over dt; zero velocity when `previous` is null or differs.
std::vector<fluid::Capsule> FluidCapsules(const TubeBodyState& body, const TubeBodyState* previous,
                                          double dt_s);

/// What the renderer draws.
render::TubeBody RenderTubeBody(const TubeBodyState& body);

CollisionTube ToCollisionTube(robot::TubeId id);

}  // namespace ctcr::engine
