#pragma once
// The tube's sweep over one world step, for the contact solve (internal to
// engine/): each backbone point's straight path from where it was at the last
// step to where it is now, in the phantom frame P, against the phantom's SDF.
// A rod that snaps or is released moves millimetres in one step; what its
// sweep meets decides whether it passes (free space), is refused (through a
// wall) or is caught (TubeContact's barriers).

#include <Eigen/Geometry>
#include <functional>

#include "engine/collision.h"
#include "engine/tube_body.h"
#include "engine/tube_contact.h"

namespace ctcr::engine {

/// The last step's backbone (st.prev_*, frame P) at arc length s: a cubic
/// Hermite through the stored points, held at the ends.
Eigen::Vector3d PreviousPointP(const TubeContactState& st, double s);

/// How deep a backbone point's path since the last step went through the
/// solid, m: the deepest SDF along it where both ends lie outside. 0 without
/// a last step.
double TunnellingDepth(const TubeBodyState& body, const Eigen::Isometry3d& X_W_P, const TubeContactState& st,
                       const PhantomCollider& collider);

/// Where a path a -> b (frame P) first comes within r of the solid, so that a
/// capsule of radius r on it touches: the fraction t of the path, that point,
/// and the SDF's outward normal there.
struct SweepEntry {
  bool found = false;
  double t = 0.0;
  Eigen::Vector3d p_P = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_P = Eigen::Vector3d::UnitZ();
};

/// Only entries before t_max are looked for. A path that starts within r of
/// the solid has no entry.
SweepEntry FirstEntry(const Eigen::Vector3d& a_P, const Eigen::Vector3d& b_P, double r,
                      const PhantomCollider& collider, double t_max = 1.0);

/// The body point whose path since the last step meets the solid first, all
/// points moving in the same time (where a snap's sweep meets the phantom),
/// skipping the arc lengths `skip` names: its index, or -1; *hit its entry.
int FirstHit(const TubeBodyState& body, const Eigen::Isometry3d& X_W_P, const TubeContactState& st,
             const PhantomCollider& collider, const std::function<bool(double s_m)>& skip, SweepEntry* hit);

/// The segment a body point belongs to for its radius and tube (the
/// segment it ends, as MakeTubeBody gives a segment its distal point's).
std::size_t SegmentOfPoint(const TubeBodyState& body, std::size_t k);

}  // namespace ctcr::engine
