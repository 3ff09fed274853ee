#include "engine/tube_contact.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/tube_body.h"
#include "engine/tube_sweep.h"

namespace ctcr::engine {

namespace {

constexpr double kMm = 1e-3;
// A contact of the last iterate or step carries its force on to a capsule's
// nearest point within this arc length (a capsule is at most 2 mm long).
constexpr double kMatchM = 1.0e-3;
// Neighbouring capsules report the same touching point (a shared end), and a
// load point splits the backbone into a capsule micrometres long: nearest
// points closer than this along the tube are one contact, the deepest.
constexpr double kOneContactM = 0.5e-3;
// Loads act strictly inside (0, tip]: a point this close to the plate or
// beyond the tip is moved onto the backbone.
constexpr double kEndClearanceM = 1e-9;
// A solve stops once an iterate's push on the stages exceeds their limit by this factor.
constexpr double kAbortLoadFactor = 2.0;

// The forces change little from one step to the next, so a solve that fails
// from the warm start is ramped only coarsely: where a 1/8 step fails, the
// world's smaller joint steps serve better than a finer ramp, at less cost.
robot::StaticsOptions RampOptions() {
  robot::StaticsOptions o;
  o.max_ramp_halvings = 3;
  return o;
}

struct Shape {
  robot::StaticsResult statics;
  TubeBodyState body;
  CollisionResult check;
};

// One candidate contact during the solve, in the base frame B.
struct Candidate {
  TubeContact c;
  Eigen::Matrix3d T_B = Eigen::Matrix3d::Identity();  // columns: normal, two tangents
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_B = Eigen::Vector3d::Zero();  // the tube's material point at the last step
  bool sliding = false;
  // A barrier: the plane (point, normal T_B.col(0)) where a snap's sweep first
  // met the phantom, held at a fixed arc length and frictionless, since the
  // SDF's nearest surface may lie on the far side of the wall it crossed.
  bool barrier = false;
  Eigen::Vector3d plane_B = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

Shape SolveShape(const robot::CtcrModel& plant, const TubeContactConfig& cfg, const robot::Joints& q,
                 const Eigen::Isometry3d& X_W_B, const PhantomCollider& collider,
                 const std::vector<robot::PointForce>& loads, robot::StaticsState* st) {
  Shape s;
  s.statics = robot::SolveStatics(plant, q, loads, st, robot::FkOutput::kBackbone, RampOptions());
  if (!s.statics.converged) return s;
  s.body = MakeTubeBody(s.statics.backbone, X_W_B);
  CollisionRequest req;
  req.compute_clearance = false;
  req.contact_margin_m = cfg.enabled ? cfg.margin_mm * kMm : 0.0;
  s.check = collider.Check(CollisionCapsules(s.body), req);
  return s;
}

Eigen::Matrix3d ContactFrame(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = n.cross(a).normalized();
  Eigen::Matrix3d T;
  T << n, t1, n.cross(t1);
  return T;
}

// A barrier at arc length s: the point's axis held on the plane through
// where its path came within r of the solid, so the capsule touches there.
Candidate Barrier(double s, const SweepEntry& e, CollisionTube tube, int capsule, double r,
                  const Eigen::Vector3d& p_B, const Eigen::Isometry3d& X_W_B, const Eigen::Isometry3d& X_W_P) {
  Candidate b;
  b.barrier = true;
  b.c.s_m = s;
  b.c.tube = tube;
  b.c.capsule_index = capsule;
  b.c.n_W = X_W_P.linear() * e.n_P;
  b.c.p_W_surface = X_W_P * e.p_P - r * b.c.n_W;
  b.c.p_W_axis = X_W_B * p_B;
  b.plane_B = X_W_B.inverse() * (X_W_P * e.p_P);
  b.radius_m = r;
  b.T_B = ContactFrame(X_W_B.linear().transpose() * b.c.n_W);
  b.c.gap_m = b.T_B.col(0).dot(p_B - b.plane_B);
  b.anchor_B = p_B;
  return b;
}

// An ordinary contact at one of the shape's proximities, its friction
// anchored at the tube's material point of the last step.
Candidate AtProximity(const CapsuleProximity& n, const Shape& shape, const robot::Joints& q,
                      const Eigen::Isometry3d& X_W_B, const Eigen::Isometry3d& X_W_P, const TubeContactState& st,
                      double s_tip) {
  const Eigen::Isometry3d X_B_W = X_W_B.inverse();
  Candidate c;
  c.c.s_m = std::clamp(n.s_m, kEndClearanceM, s_tip);
  c.c.tube = n.tube;
  c.c.capsule_index = n.capsule_index;
  c.c.p_W_axis = n.p_W_axis;
  c.c.n_W = n.n_W;
  c.c.gap_m = n.gap_m;
  const double r = shape.body.radius_m[n.capsule_index];
  c.c.p_W_surface = n.p_W_axis - (n.gap_m + r) * n.n_W;
  c.T_B = ContactFrame(X_B_W.linear() * n.n_W);
  // The material now at s was at s - dbeta a step ago (the outermost tube
  // feeds along its axis), and its surface turns with the tube.
  const int tube = static_cast<int>(n.tube);
  if (st.has_prev && !st.release_friction) {
    const double dbeta = q[3 + tube] - st.prev_q[3 + tube];
    const Eigen::Vector3d a_W = X_W_P * PreviousPointP(st, c.c.s_m - dbeta);
    const Eigen::Vector3d t_W =
        (shape.body.p_W[n.capsule_index + 1] - shape.body.p_W[n.capsule_index]).normalized();
    const double dalpha = q[tube] - st.prev_q[tube];
    c.anchor_B = X_B_W * (a_W - r * dalpha * t_W.cross(n.n_W));
  } else {
    c.anchor_B = X_B_W * n.p_W_axis;
  }
  return c;
}

// The earlier iterate's barriers on this shape: each keeps its plane and arc
// length; its gap is the shape's point there (a load point of this shape, so
// exact) against the plane. Past a corner the plane no longer bounds the
// solid, so a point still inside is pushed along the normal until it is out.
std::vector<Candidate> KeptBarriers(const Shape& shape, const std::vector<Candidate>& earlier,
                                    const Eigen::Isometry3d& X_W_B, const Eigen::Isometry3d& X_W_P,
                                    const PhantomCollider& collider) {
  std::vector<Candidate> kept;
  for (std::size_t i = 0; i < earlier.size(); ++i) {
    if (!earlier[i].barrier) continue;
    Candidate b = earlier[i];
    const Eigen::Vector3d& p_B = shape.statics.p_B_load[i];
    b.c.p_W_axis = X_W_B * p_B;
    b.anchor_B = p_B;
    b.c.gap_m = std::min(b.T_B.col(0).dot(p_B - b.plane_B),
                         collider.SignedDistanceP(X_W_P.inverse() * b.c.p_W_axis) - b.radius_m);
    kept.push_back(b);
  }
  return kept;
}

int NearestBarrier(const std::vector<Candidate>& barriers, double s) {
  int best = -1;
  double best_d = kMatchM;
  for (std::size_t i = 0; i < barriers.size(); ++i)
    if (const double d = std::abs(barriers[i].c.s_m - s); d < best_d) best_d = d, best = int(i);
  return best;
}

// Sweeping (a snap caught by the phantom), a proximity n: a point that went
// in is held on the side its path came from (a barrier), not pushed out to
// the nearest surface, which may lie beyond the wall it crossed; one back
// outside is an ordinary contact again and takes its barrier's force
// (*handed_over). False where n stays an ordinary contact.
bool SweepProximity(const CapsuleProximity& n, const Shape& shape, const Eigen::Isometry3d& X_W_B,
                    const Eigen::Isometry3d& X_W_P, const TubeContactState& st, const PhantomCollider& collider,
                    double s_tip, std::vector<Candidate>* barriers, std::vector<Candidate>* handed_over) {
  const double s = std::clamp(n.s_m, kEndClearanceM, s_tip);
  const int nb = NearestBarrier(*barriers, s);
  if (n.gap_m >= 0.0) {
    if (nb >= 0) {
      handed_over->push_back((*barriers)[nb]);
      barriers->erase(barriers->begin() + nb);
    }
    return false;
  }
  const double r = shape.body.radius_m[n.capsule_index];
  const SweepEntry e = FirstEntry(PreviousPointP(st, s), X_W_P.inverse() * n.p_W_axis, r, collider);
  if (!e.found) return false;
  Candidate b = Barrier(s, e, n.tube, n.capsule_index, r, X_W_B.inverse() * n.p_W_axis, X_W_B, X_W_P);
  if (nb >= 0) {
    b.f_B = (*barriers)[nb].f_B;
    (*barriers)[nb] = b;
  } else {
    barriers->push_back(b);
  }
  return true;
}

// Candidates from the shape's proximity list, each with the force of the
// nearest earlier contact within kMatchM; with `sweep`, barriers too.
std::vector<Candidate> Candidates(const Shape& shape, const std::vector<Candidate>& earlier,
                                  const robot::Joints& q, const Eigen::Isometry3d& X_W_B,
                                  const Eigen::Isometry3d& X_W_P, const TubeContactState& st,
                                  double s_tip, const PhantomCollider* sweep) {
  const bool sweeping = sweep && st.has_prev;
  std::vector<Candidate> out, handed_over;
  std::vector<Candidate> barriers = sweeping ? KeptBarriers(shape, earlier, X_W_B, X_W_P, *sweep)
                                             : std::vector<Candidate>{};
  for (const CapsuleProximity& n : shape.check.near) {
    if (sweeping && SweepProximity(n, shape, X_W_B, X_W_P, st, *sweep, s_tip, &barriers, &handed_over)) continue;
    if (!out.empty() && n.s_m - out.back().c.s_m < kOneContactM) {
      if (n.gap_m >= out.back().c.gap_m) continue;
      out.pop_back();  // the deeper of the two stands for both
    }
    out.push_back(AtProximity(n, shape, q, X_W_B, X_W_P, st, s_tip));
  }
  // A point whose path passed through the solid though both ends lie outside
  // (across a corner) is held where the first such path met the phantom.
  SweepEntry hit;
  const int k = sweeping ? FirstHit(shape.body, X_W_P, st, *sweep,
                                    [&](double s) { return NearestBarrier(barriers, s) >= 0; }, &hit)
                         : -1;
  if (k >= 0) {
    const std::size_t seg = SegmentOfPoint(shape.body, k);
    barriers.push_back(Barrier(std::clamp(shape.body.s_m[k], kEndClearanceM, s_tip), hit,
                               ToCollisionTube(shape.body.tube[seg]), int(seg), shape.body.radius_m[seg],
                               X_W_B.inverse() * shape.body.p_W[k], X_W_B, X_W_P));
  }
  // Each earlier force moves to the nearest candidate within kMatchM (summed
  // where two meet, so no force is counted twice); one farther from every
  // candidate has left the margin and is released.
  for (const Candidate& e : earlier)
    if (!e.barrier) handed_over.push_back(e);
  for (const Candidate& e : handed_over) {
    Candidate* best = nullptr;
    double best_d = kMatchM;
    for (Candidate& c : out)
      if (const double d = std::abs(e.c.s_m - c.c.s_m); d < best_d) best_d = d, best = &c;
    if (best) {
      best->f_B += e.f_B;
      best->sliding = best->sliding || e.sliding;
    }
  }
  out.insert(out.end(), barriers.begin(), barriers.end());
  return out;
}

// Projected Gauss-Seidel on the linearised contact problem at the current
// forces f0: p = p0 + C (f - f0); gap_i = g0_i + n_i . (p_i - p0_i); slip
// = tangential part of p_i - anchor_i. Normal: lambda_n >= 0 complementary to
// the gap; tangential: the force that stops the slip, projected onto the
// friction disk.
void Pgs(const Eigen::MatrixXd& C, const std::vector<Eigen::Vector3d>& p0, double mu, int sweeps,
         std::vector<Candidate>* cands) {
  const int n = static_cast<int>(cands->size());
  std::vector<Eigen::Matrix3d> W(n);
  std::vector<Eigen::Matrix2d> Wtt_inv(n);
  std::vector<Eigen::Vector3d> lam(n);
  for (int i = 0; i < n; ++i) {
    const Candidate& c = (*cands)[i];
    W[i] = c.T_B.transpose() * C.block<3, 3>(3 * i, 3 * i) * c.T_B;
    Wtt_inv[i] = W[i].block<2, 2>(1, 1).inverse();
    lam[i] = c.T_B.transpose() * c.f_B;
  }
  Eigen::VectorXd dp = Eigen::VectorXd::Zero(3 * n);  // C (f - f0)
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    for (int i = 0; i < n; ++i) {
      Candidate& c = (*cands)[i];
      const Eigen::Vector3d p = p0[i] + dp.segment<3>(3 * i);
      const Eigen::Vector3d local = c.T_B.transpose() * (p - c.anchor_B);
      const double gap = c.c.gap_m + c.T_B.col(0).dot(dp.segment<3>(3 * i));
      Eigen::Vector3d l = lam[i];
      l[0] = std::max(0.0, l[0] - gap / W[i](0, 0));
      // Slip after the normal update, then the tangential force that cancels it.
      const Eigen::Vector2d slip = local.tail<2>() + W[i].block<2, 1>(1, 0) * (l[0] - lam[i][0]);
      Eigen::Vector2d lt = l.tail<2>() - Wtt_inv[i] * slip;
      const double cap = c.barrier ? 0.0 : mu * l[0];
      c.sliding = lt.norm() > cap;
      if (c.sliding) lt *= lt.norm() > 0.0 ? cap / lt.norm() : 0.0;
      l.tail<2>() = lt;
      const Eigen::Vector3d df = c.T_B * (l - lam[i]);
      lam[i] = l;
      if (df.squaredNorm() == 0.0) continue;
      dp += C.middleCols<3>(3 * i) * df;
      c.f_B += df;
    }
  }
}

Eigen::Vector3d BaseForceB(const std::vector<Candidate>& cands) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const Candidate& c : cands) f += c.f_B;
  return f;
}

std::vector<robot::PointForce> Loads(const std::vector<Candidate>& cands) {
  std::vector<robot::PointForce> loads;
  for (const Candidate& c : cands) loads.push_back({c.c.s_m, c.f_B});
  return loads;
}

double MaxPenetration(const CollisionResult& check) {
  double d = 0.0;
  for (const CapsuleProximity& n : check.near) d = std::max(d, -n.gap_m);
  for (const CapsuleContact& c : check.contacts) d = std::max(d, c.penetration_m);
  return d;
}

// The final check with each force-carrying contact in it, so the contact log
// sees a tube held at the surface as touching.
void AddForces(const std::vector<TubeContact>& contacts, CollisionResult* r) {
  for (const TubeContact& t : contacts) {
    auto it = std::find_if(r->contacts.begin(), r->contacts.end(),
                           [&](const CapsuleContact& c) { return c.capsule_index == t.capsule_index; });
    if (it == r->contacts.end()) {
      CapsuleContact c;
      c.capsule_index = t.capsule_index;
      c.tube = t.tube;
      c.penetration_m = std::max(0.0, -t.gap_m);
      c.p_W_contact = t.p_W_surface;
      c.s_m = t.s_m;
      it = r->contacts.insert(std::lower_bound(r->contacts.begin(), r->contacts.end(), c,
                                               [](const CapsuleContact& a, const CapsuleContact& b) {
                                                 return a.capsule_index < b.capsule_index;
                                               }),
                              c);
    }
    it->force_N += t.f_W.norm();
  }
  r->in_contact = !r->contacts.empty();
  if (r->in_contact) {
    r->deepest = r->contacts.front();
    for (const CapsuleContact& c : r->contacts)
      if (c.penetration_m > r->deepest.penetration_m) r->deepest = c;
    r->min_clearance_m = 0.0;
  }
}

void RememberShape(const Shape& shape, const robot::Joints& q, const Eigen::Isometry3d& X_W_P,
                   TubeContactState* st) {
  const Eigen::Isometry3d X_P_W = X_W_P.inverse();
  st->prev_s_m = shape.body.s_m;
  st->prev_p_P.resize(shape.body.p_W.size());
  for (std::size_t k = 0; k < shape.body.p_W.size(); ++k) st->prev_p_P[k] = X_P_W * shape.body.p_W[k];
  st->prev_q = q;
  st->has_prev = true;
  st->release_friction = false;
}

}  // namespace

namespace {

struct Iterated {
  Shape shape;
  std::vector<Candidate> cands;  // the forces that made the shape, at the shape's contacts
  int iterations = 0;
  std::string abort;  // why the solve stopped early (the statics' own failure is in shape)
};

// The outer loop from `cands`: statics, detection, compliance, PGS, until
// nothing penetrates beyond the tolerance.
Iterated Iterate(const robot::CtcrModel& plant, const TubeContactConfig& cfg, const robot::Joints& q,
                 const Eigen::Isometry3d& X_W_B, const PhantomCollider& collider, TubeContactState* st,
                 double max_axial_force_N, std::vector<Candidate> cands, bool sweep = false) {
  const double s_tip = robot::TipArcLength(plant, q);
  const double tol = cfg.penetration_tol_mm * kMm;
  Iterated out;
  out.shape = SolveShape(plant, cfg, q, X_W_B, collider, Loads(cands), &st->statics);
  double relax = 1.0, err_prev = std::numeric_limits<double>::infinity();
  for (int it = 0; out.shape.statics.converged; ++it) {
    std::vector<Candidate> next = Candidates(out.shape, cands, q, X_W_B, collider.pose(), *st, s_tip,
                                             sweep ? &collider : nullptr);
    out.iterations = it;
    // Settled: nothing penetrates beyond the tolerance and no force pushes
    // where the tube does not touch.
    double err = MaxPenetration(out.shape.check);
    for (const Candidate& c : next) {
      if (c.T_B.col(0).dot(c.f_B) > 0.0) err = std::max(err, c.c.gap_m);
      if (c.barrier) err = std::max(err, -c.c.gap_m);
    }
    if (!cfg.enabled || next.empty() || (it > 0 && err <= tol) || it == cfg.max_outer_iterations) {
      cands = std::move(next);
      break;
    }
    // An iterate may overshoot on its way; one far past the stages' limit will not come back.
    if (-BaseForceB(next).z() > kAbortLoadFactor * max_axial_force_N) {
      out.abort = "the tube pushes back on the stages with more than " +
                  std::to_string(kAbortLoadFactor * max_axial_force_N) + " N";
      break;
    }
    // Near a snap the compliance changes fast with the forces: an iterate
    // that made things worse halves the next update, one that helped lets it grow.
    relax = err > err_prev ? 0.5 * relax : std::min(1.0, 2.0 * relax);
    err_prev = err;
    const robot::ComplianceResult comp =
        robot::ComputeCompliance(plant, q, Loads(next), {}, &st->statics, robot::FkOutput::kTipOnly, RampOptions());
    if (!comp.statics.converged) {
      out.shape.statics = comp.statics;
      break;
    }
    std::vector<Eigen::Vector3d> f_before;
    for (const Candidate& c : next) f_before.push_back(c.f_B);
    Pgs(comp.C, comp.statics.p_B_load, cfg.friction_coefficient, cfg.pgs_sweeps, &next);
    for (std::size_t i = 0; i < next.size(); ++i) next[i].f_B = f_before[i] + relax * (next[i].f_B - f_before[i]);
    cands = std::move(next);
    out.shape = SolveShape(plant, cfg, q, X_W_B, collider, Loads(cands), &st->statics);
  }
  out.cands = std::move(cands);
  return out;
}

}  // namespace

namespace {

// How far a solve is from acceptable: 0 when its shape converged, penetrates
// no deeper than max_penetration_mm and its sweep passed no deeper than
// tunnel_depth_mm; else the larger excess, m (infinite for a failed solve).
double Unaccepted(const TubeContactConfig& cfg, const Iterated& sol, const Eigen::Isometry3d& X_W_P,
                  const TubeContactState& st, const PhantomCollider& collider) {
  if (!sol.abort.empty() || !sol.shape.statics.converged) return std::numeric_limits<double>::infinity();
  if (!cfg.enabled) return 0.0;
  const double pen = MaxPenetration(sol.shape.check) - cfg.max_penetration_mm * kMm;
  const double tun = TunnellingDepth(sol.shape.body, X_W_P, st, collider) - cfg.tunnel_depth_mm * kMm;
  return std::max({0.0, pen, tun});
}

}  // namespace

TubeContactResult SolveTubeContact(const robot::CtcrModel& plant, const TubeContactConfig& cfg,
                                   const robot::Joints& q, const Eigen::Isometry3d& X_W_B,
                                   const PhantomCollider& collider, TubeContactState* st,
                                   double max_axial_force_N, SnapCatch snap_catch) {
  TubeContactResult res;
  const Eigen::Isometry3d& X_W_P = collider.pose();
  const double s_tip = robot::TipArcLength(plant, q);
  // The last step's contacts, as forces at their arc lengths.
  std::vector<Candidate> warm;
  if (cfg.enabled)
    for (const TubeContact& t : st->contacts) {
      Candidate c;
      c.c = t;
      c.c.s_m = std::clamp(t.s_m, kEndClearanceM, s_tip);
      c.f_B = X_W_B.linear().transpose() * t.f_W;
      c.T_B = ContactFrame(X_W_B.linear().transpose() * t.n_W);
      c.sliding = t.sliding;
      warm.push_back(c);
    }
  const bool had_contacts = !warm.empty();
  const robot::StaticsState statics_before = st->statics;
  Iterated sol = Iterate(plant, cfg, q, X_W_B, collider, st, max_axial_force_N, warm);
  // Past a snap of the loaded rod the warm forces lead nowhere: start again
  // from the free shape, whose contacts the loop then finds afresh.
  if (!sol.shape.statics.converged && had_contacts && sol.abort.empty())
    sol = Iterate(plant, cfg, q, X_W_B, collider, st, max_axial_force_N, {});
  // A shape reached only through the solid (a snap past a corner or across a
  // wall): the rod is caught where its sweep meets the phantom. Where the tube
  // touched nothing, a shape that went into the phantom (too deep to push
  // out, or pushing the stages back) is such a snap too, if asked for.
  const double excess = Unaccepted(cfg, sol, X_W_P, *st, collider);
  const bool tunnelled_only =
      std::isfinite(excess) && MaxPenetration(sol.shape.check) <= cfg.max_penetration_mm * kMm;
  const bool snapped_in = snap_catch == SnapCatch::kAlsoInto && !had_contacts && sol.shape.statics.converged;
  if (cfg.enabled && st->has_prev && excess > 0.0 && (tunnelled_only || snapped_in)) {
    const robot::StaticsState plain = st->statics;
    st->statics = statics_before;  // the sweep starts where the rod was
    Iterated caught =
        Iterate(plant, cfg, q, X_W_B, collider, st, std::numeric_limits<double>::infinity(), warm, true);
    if (Unaccepted(cfg, caught, X_W_P, *st, collider) == 0.0)
      sol = std::move(caught);
    else
      st->statics = plain;
  }
  const double tunnel = cfg.enabled && sol.abort.empty() && sol.shape.statics.converged
                            ? TunnellingDepth(sol.shape.body, X_W_P, *st, collider)
                            : 0.0;
  res.outer_iterations = sol.iterations;
  if (!sol.abort.empty()) {
    res.failure = sol.abort;
    return res;
  }
  Shape& shape = sol.shape;
  std::vector<Candidate>& cands = sol.cands;
  if (!shape.statics.converged) {
    res.failure = shape.statics.failure;
    ++st->failures;
    return res;  // the caller keeps its last good shape; the forces stay warm
  }
  res.backbone = std::move(shape.statics.backbone);
  // Forces on the shape they produced: the contacts that carry one or touch.
  st->contacts.clear();
  for (Candidate& c : cands) {
    c.c.f_W = X_W_B.linear() * c.f_B;
    c.c.sliding = c.sliding && c.f_B.squaredNorm() > 0.0;
    if (c.f_B.squaredNorm() > 0.0) st->contacts.push_back(c.c);
    if (c.f_B.squaredNorm() > 0.0 || c.c.gap_m < 0.0) res.contacts.push_back(c.c);
  }
  res.collision = std::move(shape.check);
  res.collision.near.clear();
  AddForces(res.contacts, &res.collision);
  res.max_penetration_m = MaxPenetration(res.collision);
  res.base_force_B = BaseForceB(cands);
  RememberShape(shape, q, X_W_P, st);
  // With contact off the tube passes through the phantom: only the statics can fail.
  const double limit = cfg.max_penetration_mm * kMm;
  res.converged = !cfg.enabled || (res.max_penetration_m <= limit && tunnel <= cfg.tunnel_depth_mm * kMm);
  if (!res.converged)
    res.failure = res.max_penetration_m > limit
                      ? "contact unresolved after " + std::to_string(res.outer_iterations) +
                            " iterations: " + std::to_string(res.max_penetration_m / kMm) + " mm deep"
                      : "the tube would pass " + std::to_string(tunnel / kMm) +
                            " mm deep through the phantom in one step";
  return res;
}

Eigen::Vector3d TotalForceW(const std::vector<TubeContact>& contacts) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const TubeContact& c : contacts) f += c.f_W;
  return f;
}

double MaxForceN(const std::vector<TubeContact>& contacts) {
  double m = 0.0;
  for (const TubeContact& c : contacts) m = std::max(m, c.f_W.norm());
  return m;
}

}  // namespace ctcr::engine
