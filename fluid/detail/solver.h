#pragma once
// The fluid's sub-step solver (internal to ctcr::fluid): its constants, scratch space and
// the Solver class, whose stages live one per file (fluid/README.md, "Layout"):
//   time_step.cpp         Solver::Run: the sub-step as a list of stages, the CFL step
//   neighbours.cpp        SortAndNeighbours: cell sort, neighbour slices, kernel values
//   contacts.cpp          Contacts: wall contacts (bodies, capsules) and the wall terms
//   density.cpp           DensityAndFactor: density, the DFSPH factor (M's diagonal)
//   pressure_operator.cpp ApplyJt, Divergence: M = J J_c^T, the operator of both solves
//   pressure_solve.cpp    PressureSolve: right-hand side, warm start, clamp; AddLoads
//   pressure_cg.cpp       SolveCg (symmetric M)    pressure_gmres.cpp  SolveGmres
//   forces.cpp            NonPressure: gravity, viscosity, surface tension, wall terms
//   integrate.cpp         Integrate: move, wall clearance projection
//   sink_source.cpp       SinkDraw, SinkRemove, Emit, Spill, the inputs' checks
// Every parallel loop is a gather over fixed chunks (thread_pool.h), and every sum runs
// in a fixed order, so results are bit-identical for any thread count.

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "fluid/fluid.h"
#include "fluid/kernels.h"
#include "fluid/detail/neighbour_slices.h"
#include "fluid/detail/thread_pool.h"

namespace ctcr::fluid::detail {

inline constexpr int64_t kChunk = 256;       // particles per work chunk (fixed: determinism)
inline constexpr int kMaxContacts = 4;       // wall contacts kept per particle
inline constexpr int64_t kPrefetchAhead = 4;  // particles between a wall query's prefetch and its use
inline constexpr int kMinNeighboursDivergence = 15;  // free-surface particles skip the divergence solve
inline constexpr int kGmresRestart = 24;     // Krylov vectors kept before a restart
// Trilinear interpolation of a 1-Lipschitz SDF has partial derivatives <= 1 (so gradient
// <= sqrt 3), plus 1 for the distance outside the baked box: 3 bounds both.
inline constexpr double kBakedLipschitz = 3.0;
inline constexpr double kClearSlackM = 1e-9;  // m, float rounding of the baked grid

struct Contact {
  Eigen::Vector3d grad_psi;  // 1/m, gradient of the wall volume fraction (into the wall)
  Eigen::Vector3d v_b;       // m/s, wall velocity at the particle
  Eigen::Vector3d n;         // unit normal, out of the solid
  double cohesion;           // cohesion kernel integrated over the solid, normal part (only with adhesion)
  double hydro_t, hydro_n;   // hydrostatic wall pressure matrix (FluidModel::wall_hydro_*)
  double friction_t, friction_n;  // 1/m^2, wall viscosity matrix (only with wall friction)
  double psi;                // wall volume fraction
  int id;                    // body index, or body_count() + capsule index
};

// A wall contact's terms of the velocity divergence, for the solver's sweeps: the
// contacts of a slice one after the other (Workspace::wall_first), so a sweep reads
// them in one loop. Read in place, the contacts' slots (kMaxContacts per particle,
// 112 bytes each) and their per-row loop were a tenth of each solver sweep (perf).
struct WallTerm {
  Eigen::Vector3d grad_psi;  // Contact::grad_psi
  Eigen::Vector3d v_b;       // Contact::v_b
  int64_t i;                 // particle
  int lane;                  // its lane in the slice
  int id;                    // Contact::id
};

struct Workspace {
  std::unique_ptr<ThreadPool> pool;
  int threads = 0;
  // Sorting.
  std::vector<std::pair<uint64_t, int64_t>> keyed;
  std::vector<uint64_t> cell_key;
  std::vector<int64_t> cell_start;
  std::vector<double> tmp;
  // Neighbours (neighbour_slices.h), per-chunk build buffers.
  NeighbourSlices nb;
  std::vector<std::vector<int32_t>> chunk_cand;  // the chunk's rows, one after the other
  std::vector<std::vector<double>> chunk_pair;
  std::vector<std::vector<int32_t>> chunk_slot;  // one slice's slot indices
  std::vector<std::vector<int64_t>> chunk_off;   // each row's first in chunk_cand (pass 1)
  // Per particle.
  std::vector<double> rho, inv_diag, q, dq, qdiv, err, nx, ny, nz, ax, ay, az;
  std::vector<double> r, z, pv, Ap;  // PCG vectors
  std::vector<std::vector<double>> krylov;  // GMRES basis (unsymmetric wall pressure)
  std::vector<char> active;          // PCG active set
  std::vector<int32_t> n_contacts;
  std::vector<double> body_dist;  // m, least baked distance to a body at the sub-step start
  // m, lower bound of body_dist at the next sub-step start (Integrate), per particle;
  // empty when unknown. Contacts skips the queries it rules out of wall reach.
  std::vector<double> body_lb;
  std::vector<BodyLoad> load_partial;  // per chunk and body (AddLoads)
  std::vector<Contact> contacts;
  std::vector<WallTerm> wall;         // the contacts, slice by slice, in lane and contact order
  std::vector<WallTerm> wall_by_particle;  // the same, each chunk's in particle order (AddLoads)
  std::vector<int64_t> wall_first;    // per slice, then one past the last: first in wall
  std::vector<double> partial;  // per-chunk reduction slots
};

/// The state's workspace, made on first use, with a pool of `threads` workers (remade
/// when the count changes): shared by the solver and detail::ParallelFor (fluid.cpp).
Workspace& WorkspaceWithPool(FluidState& s, int threads);

/// Body poses (and their inverses) and capsules at one instant of a sub-step.
struct Poses {
  std::vector<Eigen::Isometry3d> X_W_body;
  std::vector<Eigen::Isometry3d> X_body_W;
  std::vector<Eigen::Vector3d> v_W, w_W;
  std::vector<Capsule> capsules;
};

/// An impulse (N s) on a wall, at a point: collected per chunk inside a parallel loop,
/// then handed to the bodies in chunk order (Solver::FlushHits).
struct Hit {
  int id;             // Contact::id
  Eigen::Vector3d J;  // N s
  Eigen::Vector3d p;  // m, world frame
};

/// Boxes around the capsules, each grown by a reach plus kClearSlackM: a point outside
/// a capsule's box is farther than the reach from its surface, so a query whose effect
/// needs a distance under the reach can be skipped with identical results. Most
/// particles are far from the tube, and its capsules were queried for every one.
class CapsuleCull {
 public:
  CapsuleCull(const std::vector<Capsule>& caps, double reach) {
    boxes_.reserve(caps.size());
    for (const Capsule& c : caps) {
      const double grow = c.radius_m + std::max(reach, 0.0) + kClearSlackM;
      Eigen::AlignedBox3d box(c.a_W.cwiseMin(c.b_W), c.a_W.cwiseMax(c.b_W));
      box.min().array() -= grow;
      box.max().array() += grow;
      boxes_.push_back(box);
      all_.extend(box);
    }
  }
  bool AnyNear(const Eigen::Vector3d& p) const { return all_.contains(p); }
  bool Near(size_t k, const Eigen::Vector3d& p) const { return boxes_[k].contains(p); }

 private:
  std::vector<Eigen::AlignedBox3d> boxes_;
  Eigen::AlignedBox3d all_;  // empty when there are no capsules
};

// Particle columns (fluid.cpp). Appends a whole particle (no pressure yet, no density:
// it was not there at the sub-step's start) to every per-particle column.
void AppendParticle(FluidState& s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W);
// Keeps, in order, the rows of every column that `remove` does not flag.
void KeepUnflagged(const std::vector<std::vector<double>*>& cols, const std::vector<char>& remove);
// The end of a world step, stepped or held still: its count, and the poses the next
// one starts from (sub-steps interpolate from them).
void EndWorldStep(int body_count, FluidState& s, const StepInputs& in);
// Throws std::invalid_argument naming the first enabled sink's or source's field outside
// its range (fluid.h, Step). Disabled ones are not read, so not checked (sink_source.cpp).
void CheckSinksAndSources(const StepInputs& in);

struct GmresState;  // one GMRES cycle's basis and dense arrays (pressure_gmres.cpp)

/// One world step's sub-steps. FluidModel befriends it by name.
class Solver {
 public:
  Solver(const FluidModel& m, FluidState& s, const StepInputs& in)
      : m_(m), p_(m.params()), s_(s), in_(in), k_(m.h_) {
    w_ = &WorkspaceWithPool(s_, p_.thread_count);
    rho0_ = p_.rest_density_kg_per_m3;
    wall_c_ = p_.wall_pressure_factor;
    mass_ = m.mass_kg_;
    h_ = m.h_;
    g_ = in.gravity_scale *
         Eigen::Vector3d(p_.gravity_m_per_s2[0], p_.gravity_m_per_s2[1], p_.gravity_m_per_s2[2]);
  }

  StepResult Run();

 private:
  // One pressure solve's outcome: its iterations, and whether it ended within its tolerance.
  struct SolveResult {
    int iterations = 0;
    bool converged = true;
  };
  // One sub-step's statistics, added to the world step's result (time_step.cpp).
  struct SubStepCounts {
    int iterations = 0, divergence_iterations = 0, unconverged = 0;
    int64_t wall_projections = 0, removed = 0, emitted = 0;
  };

  int64_t N() const { return s_.size(); }
  // A particle a sink's capture is fading out (FluidParams::sink_fade_substeps).
  bool Leaving(int64_t i) const { return !s_.mass_fraction.empty() && s_.mass_fraction[i] < 1.0; }
  int64_t Chunks() const { return (N() + kChunk - 1) / kChunk; }
  template <class F>
  void For(F&& f) {  // f(i0, i1, chunk)
    const int64_t n = N();
    const auto chunk = [&](int64_t c) {
      const int64_t i0 = c * kChunk, i1 = std::min(n, i0 + kChunk);
      f(i0, i1, c);
    };
    if (n < p_.min_particles_for_threads) {
      for (int64_t c = 0; c < Chunks(); ++c) chunk(c);  // the same chunks: the same results
    } else {
      w_->pool->Run(Chunks(), chunk);
    }
  }
  // The slices of the work chunk [i0, i1): f(slice, rows), rows = its real lanes.
  template <class F>
  static void ForSlices(int64_t i0, int64_t i1, F&& f) {
    for (int64_t r0 = i0; r0 < i1; r0 += kLanes)
      f(r0 / kLanes, static_cast<int>(std::min<int64_t>(kLanes, i1 - r0)));
  }
  double SumPartials(int64_t chunks, int64_t offset = 0) const {
    double acc = 0.0;
    for (int64_t c = 0; c < chunks; ++c) acc += w_->partial[offset + c];
    return acc;
  }
  double MaxPartials(int64_t chunks) const {
    double acc = 0.0;
    for (int64_t c = 0; c < chunks; ++c) acc = std::max(acc, w_->partial[c]);
    return acc;
  }

  // time_step.cpp
  void SetPoses(double frac, Poses* out);
  double SubStepDt(double t, double T, double vmax);  // s, and sets start_ and end_
  SubStepCounts SubStep(double dt);
  double MaxSpeed(bool* finite);
  double FarthestParticleM(int b) const;  // m, from body b's origin at the sub-step start
  void Finish(double T, double dt_sum, double vmax, StepResult* res);
  // neighbours.cpp
  void SortAndNeighbours();
  void SortByCell();
  void NeighbourRows();
  void NeighbourSlots();
  // contacts.cpp
  void Contacts(const Poses& poses);
  void ParticleContacts(const Poses& poses, const CapsuleCull& cull, int64_t i, bool far_i);
  void WallTerms();
  // density.cpp
  void DensityAndFactor();
  // pressure_operator.cpp: J^T x into w_->ax, ay, az; J v over slice sl into out.
  void ApplyJt(const std::vector<double>& x);
  void Divergence(const std::vector<double>& vx, const std::vector<double>& vy,
                  const std::vector<double>& vz, bool with_wall_velocity, int64_t sl, int rows,
                  std::vector<double>& out) const;
  void ApplyVelocity(const std::vector<double>& x, double dt);  // v -= dt J^T x
  // The operator: out = M x = J J_c^T x on the active set (0 off it), then, in the same
  // pass over each chunk, tail(i0, i1, chunk) (the solvers' fused reductions).
  template <class F>
  void Apply(const std::vector<double>& x, std::vector<double>& out, F&& tail) {
    ApplyJt(x);
    Workspace& w = *w_;
    For([&](int64_t i0, int64_t i1, int64_t ch) {
      ForSlices(i0, i1, [&](int64_t sl, int rows) { Divergence(w.ax, w.ay, w.az, false, sl, rows, out); });
      for (int64_t i = i0; i < i1; ++i) out[i] = w.active[i] ? out[i] : 0.0;
      tail(i0, i1, ch);
    });
  }
  // pressure_solve.cpp, pressure_cg.cpp, pressure_gmres.cpp
  SolveResult PressureSolve(bool divergence, double dt);
  void PressureRhs(bool divergence, double dt, const std::vector<double>& q);
  int SolveCg(double dt, double tol, double* res);
  int SolveGmres(double dt, double tol, double* res);
  double GmresArnoldi(GmresState& G, int j);
  double GmresRotate(GmresState& G, int j, double hn);
  void GmresUpdate(GmresState& G, int j);
  double GmresRestart(GmresState& G);
  void AddLoads(const std::vector<double>& qv, double dt);
  // forces.cpp
  void NonPressure(double dt);
  void SurfaceNormals();
  void ViscositySums(int64_t i0, int64_t i1);  // into w_->ax, ay, az
  void SurfaceTension(int64_t i, double gamma, double* t) const;
  void HydrostaticWall(int64_t i, double dt, double* v, std::vector<Hit>& hits) const;
  void WallFriction(int64_t i, double dt, double friction, const double* v0, double* v,
                    std::vector<Hit>& hits) const;
  void Adhesion(double dt, double wall_gamma);
  // integrate.cpp
  int64_t Integrate(double dt, const Poses& end);  // returns the projected count
  // sink_source.cpp
  void SinkDraw();
  int64_t SinkRemove(double dt);
  int64_t Emit(double dt);
  int64_t Spill();
  // Loads on the walls (pressure_solve.cpp).
  void AddImpulse(int id, const Eigen::Vector3d& J, const Eigen::Vector3d& p_W);
  void FlushHits(const std::vector<std::vector<Hit>>& hits);  // chunk by chunk, in order

  const FluidModel& m_;
  const FluidParams& p_;
  FluidState& s_;
  const StepInputs& in_;
  CubicKernel k_;
  Workspace* w_ = nullptr;
  double rho0_ = 0, mass_ = 0, h_ = 0;
  double wall_c_ = 1.0;  // wall pressure factor (FluidParams::wall_pressure_factor)

  Eigen::Vector3d g_;
  Poses start_, end_;
  std::vector<BodyLoad> impulses_;  // N s, per body then one for all capsules
  double mean_err_ = 0.0, max_err_ = 0.0;
};

}  // namespace ctcr::fluid::detail
