#include "fluid/wall_film.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "fluid/detail/parallel_for.h"
#include "fluid/detail/range_checker.h"

namespace ctcr::fluid {
namespace {

// A film parcel moves at most this fraction of the kernel radius per sub-step, so the
// thickness it reads changes little along the way (explicit Euler on a smooth field).
constexpr double kMaxMoveOfKernel = 0.1;
// Projection passes back onto the surface after a move: on a curved wall the first pass
// along the normal at the start point leaves a second-order error; the second removes it.
constexpr int kProjectionPasses = 2;
// A parcel rejoins the pool when a pool particle is nearer than this many spacings.
constexpr double kMergeSpacings = 1.0;
// A returned particle needs this much room: the source's own rule (sink.h).
constexpr double kReturnRoomSpacings = 0.9;
// Tries up the wall, half a spacing apart, for a free place to return a particle.
constexpr int kReturnTries = 24;
// Fixed-point passes for each parcel's support from its thickness when seeding; a step
// makes one from the last estimate, taken under a tenth of a support away.
constexpr int kSeedSupportPasses = 3;
// A stranded particle joins the film only where it leaves the film under this fraction
// of max_thickness_m, where a puddle turns into particles: without the gap a particle made
// of a puddle spreads back into it at once (a bowl's drained film cycled 8,000 times in 2 s).
constexpr double kAbsorbHysteresis = 0.5;
constexpr double kGoldenAngle = 2.399963229728653;  // rad, pi (3 - sqrt 5): Vogel's spiral

/// Wendland C2 in 2D of support R: the film's areal density from its parcels (1/m^2).
struct Wendland2D {
  explicit Wendland2D(double R) : R(R), norm(7.0 / (M_PI * R * R)) {}
  double operator()(double r) const {
    const double q = r / R;
    if (q >= 1.0) return 0.0;
    const double a = 1.0 - q;
    return norm * a * a * a * a * (1.0 + 4.0 * q);
  }
  double R, norm;  // m, 1/m^2
};

/// Points sorted into cubic cells; queries visit the cells within reach of a point in a
/// fixed order (rows along x, row by row), so sums over neighbours are deterministic.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& pts, double cell) : cell_(cell) {
    const int64_t n = int64_t(pts.size());
    if (n == 0) return;
    std::vector<Eigen::Vector3i> cell_of(n);
    std::vector<std::pair<uint64_t, int64_t>> keyed(n);
    lo_ = hi_ = Cell(pts[0]);
    for (int64_t i = 0; i < n; ++i) {
      cell_of[i] = Cell(pts[i]);
      keyed[i] = {Key(cell_of[i]), i};
      lo_ = lo_.cwiseMin(cell_of[i]);
      hi_ = hi_.cwiseMax(cell_of[i]);
    }
    std::sort(keyed.begin(), keyed.end());
    // The points in key order: a scan reads them as one stream.
    idx_.resize(n); pts_.resize(n);
    for (int64_t m = 0; m < n; ++m) {
      idx_[m] = keyed[m].second;
      pts_[m] = pts[idx_[m]];
    }
    // Each cell's first point, in a table over the points' box (key order is the
    // table's order), where the box is not much emptier than the points are many: a
    // row's run is then two lookups, not a binary search over all the points.
    const Eigen::Array3i ext = (hi_ - lo_).array() + 1;
    const double cells = double(ext.x()) * ext.y() * ext.z();
    if (cells > double(kDenseCellsPerPoint) * n + kDenseCellsAlways) {
      keys_.resize(n);
      for (int64_t m = 0; m < n; ++m) keys_[m] = keyed[m].first;
      return;
    }
    nx_ = ext.x(); ny_ = ext.y();
    start_.assign(int64_t(cells) + 1, 0);
    for (const Eigen::Vector3i& q : cell_of) ++start_[CellIndex(q) + 1];
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  }
  /// f(j, r2) for every point j with |p_j - p|^2 < r^2, cell by cell in a fixed order.
  template <class F>
  void ForNear(const Eigen::Vector3d& p, double r, F&& f) const {
    const double r2 = r * r;
    VisitRuns(p, r, [&](int64_t m, int64_t end) {
      for (; m < end; ++m) {
        const double d2 = (pts_[m] - p).squaredNorm();
        if (d2 < r2) f(idx_[m], d2);
      }
      return true;
    });
  }
  /// How many points j within r of p have pred(j), counted in the same order and no
  /// further than limit + 1: whether there are more than limit is all a caller asks.
  template <class P>
  int CountNear(const Eigen::Vector3d& p, double r, int limit, P&& pred) const {
    const double r2 = r * r;
    int count = 0;
    VisitRuns(p, r, [&](int64_t m, int64_t end) {
      for (; m < end; ++m)
        if ((pts_[m] - p).squaredNorm() < r2 && pred(idx_[m]) && ++count > limit) return false;
      return true;
    });
    return count;
  }
  /// The sum of w(|p_j - p|) over the same points, added in the same order.
  template <class W>
  double SumNear(const Eigen::Vector3d& p, double r, const W& w) const {
    const double r2 = r * r;
    double sum = 0.0;
    VisitRuns(p, r, [&](int64_t m, int64_t end) {
      double s = sum;  // in a register through the run: the same additions in the same order
      for (; m < end; ++m) {
        const double d2 = (pts_[m] - p).squaredNorm();
        if (d2 < r2) s += w(std::sqrt(d2));
      }
      sum = s;
      return true;
    });
    return sum;
  }

 private:
  /// g(m, end) for each run [m, end) of points (in key order) in the cells within reach
  /// of p, until g returns false. Rows of cells, and cells at a row's ends, that lie
  /// wholly beyond r are skipped: the points they hold fail the distance test anyway.
  template <class G>
  void VisitRuns(const Eigen::Vector3d& p, double r, G&& g) const {
    if (pts_.empty()) return;
    const Eigen::Vector3i c = Cell(p);
    const int k = int(std::ceil(r / cell_));
    // A cell is skipped only when it lies beyond r by this margin, far above the
    // rounding of Cell() and of the distance test (1e-12 m at a 1 mm cell).
    const double reach = r + 1e-9 * cell_, reach2 = reach * reach;
    // Distance from v to the cell [i, i + 1) cell_ along one axis.
    const auto gap = [&](double v, int i) { return std::max({0.0, i * cell_ - v, v - (i + 1) * cell_}); };
    for (int z = std::max(c.z() - k, lo_.z()); z <= std::min(c.z() + k, hi_.z()); ++z) {
      const double gz = gap(p.z(), z);
      if (gz * gz > reach2) continue;
      for (int y = std::max(c.y() - k, lo_.y()); y <= std::min(c.y() + k, hi_.y()); ++y) {
        const double gy = gap(p.y(), y), g2 = gy * gy + gz * gz;
        if (g2 > reach2) continue;
        const double rx = std::sqrt(reach2 - g2);
        const int x0 = std::max({c.x() - k, lo_.x(), int(std::floor((p.x() - rx) / cell_))});
        const int x1 = std::min({c.x() + k, hi_.x(), int(std::floor((p.x() + rx) / cell_))});
        if (x0 > x1) continue;
        // The row's cells x0..x1 are one run of keys.
        bool go_on;
        if (!start_.empty()) {
          go_on = g(start_[CellIndex({x0, y, z})], start_[CellIndex({x1, y, z}) + 1]);
        } else {
          const int64_t m = std::lower_bound(keys_.begin(), keys_.end(), Key({x0, y, z})) - keys_.begin();
          go_on = g(m, std::upper_bound(keys_.begin() + m, keys_.end(), Key({x1, y, z})) - keys_.begin());
        }
        if (!go_on) return;
      }
    }
  }
  // The cell table is made where the points' box has at most this many cells per point,
  // plus this many (a few MB at most beyond the points' own share).
  static constexpr int kDenseCellsPerPoint = 64;
  static constexpr int kDenseCellsAlways = 1 << 18;
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return {int(std::floor(p.x() / cell_)), int(std::floor(p.y() / cell_)), int(std::floor(p.z() / cell_))};
  }
  static uint64_t Key(const Eigen::Vector3i& c) {
    auto u = [](int v) { return uint64_t(uint32_t(v + (1 << 20))) & 0x1FFFFF; };  // 21 bits each
    return (u(c.z()) << 42) | (u(c.y()) << 21) | u(c.x());
  }
  int64_t CellIndex(const Eigen::Vector3i& q) const {
    return (int64_t(q.z() - lo_.z()) * ny_ + (q.y() - lo_.y())) * nx_ + (q.x() - lo_.x());
  }
  double cell_;
  std::vector<uint64_t> keys_;            // per point in key order: its cell's key (no table only)
  std::vector<int64_t> idx_;              // its index in the caller's points
  std::vector<Eigen::Vector3d> pts_;      // its position
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), hi_ = Eigen::Vector3i::Zero();  // the points' cells' box
  int64_t nx_ = 0, ny_ = 0;
  std::vector<int64_t> start_;            // per cell of the box, then the end: its first point (empty: none made)
};

/// Moves p_B onto the body's surface along the baked normal; returns that normal.
Eigen::Vector3d Project(const FluidModel& fluid, int body, Eigen::Vector3d& p_B) {
  Eigen::Vector3d n_B = Eigen::Vector3d::UnitZ();
  for (int k = 0; k < kProjectionPasses; ++k) {
    const double d = fluid.BodyDistance(body, p_B, &n_B);
    p_B -= d * n_B;
  }
  fluid.BodyDistance(body, p_B, &n_B);
  return n_B;
}

/// fn(i0, i1) over [0, n): on the fluid's workers in StepFilm (parallel_for.h), in one
/// piece where there are none.
using ForRange = std::function<void(int64_t n, const std::function<void(int64_t, int64_t)>& fn)>;
void InOnePiece(int64_t n, const std::function<void(int64_t, int64_t)>& fn) { fn(0, n); }

/// The film's thickness at each parcel: the parcels' areal density, each read with the
/// support its spacing asks for: `passes` fixed-point passes from `guess` (the last
/// thickness; missing or <= 0: none).
std::vector<double> Thickness(const WallFilmModel& film, const std::vector<Eigen::Vector3d>& p_B,
                              const std::vector<double>& guess, const ForRange& for_range,
                              int passes = 1) {
  const WallFilmParams& P = film.params();
  const double v = film.parcel_volume_m3();
  const auto support = [&](double h) {
    return h > 0.0 ? std::clamp(P.kernel_spacings * std::sqrt(v / h), P.kernel_radius_m, P.max_kernel_radius_m)
                   : P.max_kernel_radius_m;
  };
  std::vector<double> h(p_B.size(), 0.0);
  for (size_t i = 0; i < p_B.size(); ++i) h[i] = i < guess.size() ? guess[i] : 0.0;
  const PointGrid grid(p_B, P.kernel_radius_m);
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<double> next(p_B.size(), 0.0);
    for_range(int64_t(p_B.size()), [&](int64_t i0, int64_t i1) {
      for (int64_t i = i0; i < i1; ++i) {
        const double R = support(h[i]);
        next[i] = v * grid.SumNear(p_B[i], R, Wendland2D(R));
      }
    });
    h.swap(next);
  }
  return h;
}

std::vector<Eigen::Vector3d> Positions(const FluidState& s) {
  std::vector<Eigen::Vector3d> p(s.size());
  for (int64_t i = 0; i < s.size(); ++i) p[i] = s.position(i);
  return p;
}

}  // namespace

WallFilmModel::WallFilmModel(const FluidModel& fluid, int body, const WallFilmParams& params)
    : params_(params), body_(body) {
  if (body < 0 || body >= fluid.body_count())
    throw std::invalid_argument("WallFilmModel: body " + std::to_string(body) + " is not in [0, " +
                                std::to_string(fluid.body_count() - 1) + "]");
  detail::RangeChecker check{"WallFilmParams"};
  params_.Serialize(check);
  if (const std::string msg = params_.Check(); !msg.empty()) throw std::invalid_argument("WallFilmParams: " + msg);
  parcel_volume_m3_ = fluid.particle_volume_m3() / params_.parcels_per_particle;
  nu_ = fluid.params().kinematic_viscosity();
  if (!(nu_ > 0.0))
    throw std::invalid_argument("WallFilmModel: the film drains by viscosity, which is 0 (FluidParams.dynamic_viscosity_pa_s)");
}

double FilmVolumeM3(const WallFilmModel& film, const WallFilmState& s) {
  return double(s.parcels() + s.pending_parcels) * film.parcel_volume_m3();
}

void SeedFilm(const WallFilmModel& film, const FluidModel& fluid, WallFilmState& s, double thickness_m,
              const Eigen::Vector3d& lo_B, const Eigen::Vector3d& hi_B,
              const std::function<bool(const Eigen::Vector3d&)>& region) {
  if (!(thickness_m > 0.0))
    throw std::invalid_argument("SeedFilm: thickness_m must be > 0, got " + std::to_string(thickness_m));
  // Nodes of a cubic lattice of step b within b/2 of a surface are 1 / b^2 per unit area
  // on average: the band's volume b A over b^3 per node.
  const double b = std::sqrt(film.parcel_volume_m3() / thickness_m);
  // Nodes at lo + b (i + 1/2) up to hi: each node's cell centre inside the box.
  const Eigen::Array3d nodes = (((hi_B - lo_B) / b).array() + 0.5).floor().max(0.0);
  if (nodes.prod() > 1e8)
    throw std::invalid_argument("SeedFilm: the box over the parcel spacing gives over 1e8 lattice points");
  const Eigen::Vector3i n = nodes.cast<int>();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        Eigen::Vector3d p = lo_B + b * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        if (std::abs(fluid.BodyDistance(film.body(), p)) >= 0.5 * b) continue;
        Project(fluid, film.body(), p);
        if (region && !region(p)) continue;
        s.p_B.push_back(p);
        ++s.seeded_parcels;
      }
  s.thickness_m.resize(s.p_B.size(), thickness_m);
  s.thickness_m = Thickness(film, s.p_B, s.thickness_m, InOnePiece, kSeedSupportPasses);
}

namespace {

// One StepFilm: its inputs, the liquid's positions and grid, and what its stages hand on
// (the stranded particles, the parcels gone, the particles returned). The stages, in
// order: FindStranded, Deposit, Drain, DrawBySinks, MergeIntoPool, ReturnPuddles,
// ReturnPending, Exchange.
class FilmStep {
 public:
  FilmStep(const WallFilmModel& film, const FluidModel& fluid, WallFilmState& s, FluidState& liquid,
           const FilmStepInputs& in)
      : film_(film), fluid_(fluid), s_(s), liquid_(liquid), in_(in), P(film.params()),
        body(film.body()), M(P.parcels_per_particle), v(film.parcel_volume_m3()),
        R(P.kernel_radius_m), sp(fluid.params().particle_spacing_m), h(fluid.support_radius_m()),
        X_W_B(in.pose.X_W_body), X_B_W(X_W_B.inverse()), n(liquid.size()), p_W(Positions(liquid)),
        particles(p_W, h), stranded(n, 0), pool_memo(n, -1) {
    const auto& g = fluid.params().gravity_m_per_s2;
    g_W = in.gravity_scale * Eigen::Vector3d(g[0], g[1], g[2]);
    g_B = X_B_W.linear() * g_W;
    // Loops whose iterations write only their own entries run on the fluid's workers.
    parallel = [this](int64_t count, const std::function<void(int64_t, int64_t)>& fn) {
      detail::ParallelFor(fluid_, liquid_, count, fn);
    };
  }

  FilmStepResult Run() {
    FindStranded();
    Deposit();
    Drain();
    DrawBySinks();
    MergeIntoPool();
    ReturnPuddles();
    ReturnPending();
    Exchange();
    return res;
  }

 private:
  // Pool particles (more than strand_max_neighbours neighbours) are what a parcel merges
  // into. Pool or not, counted only where asked (the wall's layer, the film's reach):
  // counting all 12,000 particles' neighbours was most of the film's step.
  bool IsPool(int64_t i) {
    if (pool_memo[i] < 0) {
      const int most = P.strand_max_neighbours;
      pool_memo[i] = (liquid_.mass_fraction.empty() || liquid_.mass_fraction[i] >= 1.0) &&  // not a sink's
                     particles.CountNear(p_W[i], h, most, [&](int64_t j) { return j != i; }) > most;
    }
    return pool_memo[i] == 1;
  }

  // 1. Stranded particles (few neighbours, within a spacing of the wall, not beside a
  // capsule, on a thin film) join the film; a droplet on a puddle does neither.
  void FindStranded() {
    // A droplet joins the film only where the film stays well under max_thickness_m with it:
    // a particle the film has just made of a puddle would otherwise spread back into it.
    const PointGrid film_grid(s_.p_B, R);
    const Wendland2D film_kernel(R);
    const auto film_at = [&](const Eigen::Vector3d& p_B) { return v * film_grid.SumNear(p_B, R, film_kernel); };
    // Liquid beside a capsule (the tube) is no stranded droplet: the tube takes its
    // neighbours' place, and the sink at its tip is there to draw it.
    const auto near_capsule = [&](const Eigen::Vector3d& q_W) {
      for (const Capsule& c : in_.capsules)
        if (CapsuleDistance(c, q_W) < h) return true;
      return false;
    };
    // The wall's layer and its pool counts first, on the workers (each particle writes only
    // its own entries); then the stranded ones in order.
    std::vector<char> on_wall(n, 0);
    parallel(n, [&](int64_t i0, int64_t i1) {
      for (int64_t i = i0; i < i1; ++i) {
        if (!liquid_.mass_fraction.empty() && liquid_.mass_fraction[i] < 1.0) continue;  // a sink's
        if (fluid_.BodyDistance(body, X_B_W * p_W[i]) >= sp) continue;
        on_wall[i] = 1;
        IsPool(i);
      }
    });
    for (int64_t i = 0; i < n; ++i) {
      if (!on_wall[i] || IsPool(i)) continue;
      const Eigen::Vector3d p_B = X_B_W * p_W[i];
      if (!near_capsule(p_W[i]) && film_at(p_B) + P.deposit_thickness_m <= kAbsorbHysteresis * P.max_thickness_m) {
        stranded[i] = 1;
        foot_B.push_back(p_B);
      }
    }
  }

  // 2. Each spreads over a disc of the deposit thickness, parcels on Vogel's spiral.
  void Deposit() {
    const double r_disc = std::sqrt(fluid_.particle_volume_m3() / (M_PI * P.deposit_thickness_m));
    for (Eigen::Vector3d f : foot_B) {
      const Eigen::Vector3d n_B = Project(fluid_, body, f);
      const Eigen::Vector3d t1 = n_B.unitOrthogonal(), t2 = n_B.cross(t1);
      for (int k = 0; k < M; ++k) {
        const double r = r_disc * std::sqrt((k + 0.5) / M), a = k * kGoldenAngle;
        Eigen::Vector3d p = f + r * (std::cos(a) * t1 + std::sin(a) * t2);
        Project(fluid_, body, p);
        s_.p_B.push_back(p);
        s_.thickness_m.push_back(P.deposit_thickness_m);
      }
    }
    res.absorbed_particles = int64_t(foot_B.size());
    s_.absorbed_particles += res.absorbed_particles;
  }

  // 3. Drainage: u = g_t h^2 / (3 nu), sub-stepped so no parcel moves over a tenth of R.
  void Drain() {
    double t = 0.0;
    std::vector<Eigen::Vector3d> u_B(s_.p_B.size()), n_B(s_.p_B.size());
    // The wall's normal at each parcel; after a move, the one its projection ends on.
    parallel(s_.parcels(), [&](int64_t i0, int64_t i1) {
      for (int64_t i = i0; i < i1; ++i) fluid_.BodyDistance(body, s_.p_B[i], &n_B[i]);
    });
    while (t < in_.dt_s * (1.0 - 1e-12) && !s_.p_B.empty()) {
      s_.thickness_m = Thickness(film_, s_.p_B, s_.thickness_m, parallel);
      const std::vector<double>& th = s_.thickness_m;
      double umax = 0.0;
      for (size_t i = 0; i < s_.p_B.size(); ++i) {
        const Eigen::Vector3d g_t = g_B - g_B.dot(n_B[i]) * n_B[i];
        const double hi = std::min(th[i], P.max_thickness_m);
        u_B[i] = g_t * (hi * hi / (3.0 * film_.kinematic_viscosity()));
        umax = std::max(umax, u_B[i].norm());
      }
      const double remain = in_.dt_s - t;
      const double pieces = std::max(1.0, std::ceil(remain * umax / (kMaxMoveOfKernel * R) - 1e-9));
      const double dt = remain / pieces;
      parallel(s_.parcels(), [&](int64_t i0, int64_t i1) {
        for (int64_t i = i0; i < i1; ++i) {
          s_.p_B[i] += dt * u_B[i];
          n_B[i] = Project(fluid_, body, s_.p_B[i]);
        }
      });
      res.max_speed_m_per_s = std::max(res.max_speed_m_per_s, umax);
      t += dt;
      ++res.substeps;
    }
  }

  // 4. Sinks draw parcels in their capture zone, nearest first, within the flow cap less
  // what they took as particles (in order, the particles' share from the first).
  void DrawBySinks() {
    gone.assign(s_.p_B.size(), 0);
    int64_t owed = int64_t(M) * in_.sink_particles_this_step;
    for (const Sink& sk : in_.sinks) {
      if (!sk.enabled) continue;
      int64_t budget = int64_t(std::floor(sk.flow_cap_m3_per_s * in_.dt_s / v)) - owed;
      owed = std::max<int64_t>(-budget, 0);
      if (budget <= 0) continue;
      const Eigen::Vector3d c_B = X_B_W * sk.position_W;
      std::vector<std::pair<double, int64_t>> cand;
      for (size_t i = 0; i < s_.p_B.size(); ++i) {
        const double d2 = (s_.p_B[i] - c_B).squaredNorm();
        if (!gone[i] && d2 < sk.capture_radius_m * sk.capture_radius_m) cand.push_back({d2, int64_t(i)});
      }
      std::sort(cand.begin(), cand.end());
      const int64_t take = std::min<int64_t>(budget, int64_t(cand.size()));
      for (int64_t c = 0; c < take; ++c) gone[cand[c].second] = 1;
      res.removed_parcels += take;
    }
    s_.removed_parcels += res.removed_parcels;
  }

  // 5. Parcels that reach the pool leave the film; each M of them return one particle at
  // the pool's edge: the first free place up the wall from the last to join
  // (ReturnPending).
  void MergeIntoPool() {
    for (size_t i = 0; i < s_.p_B.size(); ++i) {
      if (gone[i]) continue;
      const bool near = particles.CountNear(X_W_B * s_.p_B[i], kMergeSpacings * sp, 0,
                                            [&](int64_t j) { return !stranded[j] && IsPool(j); }) > 0;
      if (!near) continue;
      gone[i] = 1;
      ++s_.pending_parcels;
      s_.p_B_pending = s_.p_B[i];
    }
  }

  // Room for a particle at c_W: off the wall and the capsules, no particle staying
  // (stranded ones leave) or returned this step within kReturnRoomSpacings.
  bool FreeAt(const Eigen::Vector3d& c_W) {
    const double room = kReturnRoomSpacings * sp;
    if (fluid_.BodyDistance(body, X_B_W * c_W) < 0.5 * sp) return false;
    for (const Capsule& c : in_.capsules)
      if (CapsuleDistance(c, c_W) < 0.5 * sp) return false;
    if (particles.CountNear(c_W, room, 0, [&](int64_t j) { return !stranded[j]; }) > 0) return false;
    for (const auto& a : add_W)
      if ((a - c_W).squaredNorm() < room * room) return false;
    return true;
  }

  // A puddle: the thickest parcels first, each with its M - 1 nearest in the film.
  void ReturnPuddles() {
    // The drainage's last estimate, taken under a tenth of a support before the move.
    const std::vector<double>& th = s_.thickness_m;
    std::vector<std::pair<double, int64_t>> thick;
    for (size_t i = 0; i < s_.p_B.size(); ++i)
      if (!gone[i] && th[i] > P.max_thickness_m) thick.push_back({-th[i], int64_t(i)});
    std::sort(thick.begin(), thick.end());
    const PointGrid parcels(s_.p_B, R);
    std::vector<std::pair<double, int64_t>> group;
    // The room first: a puddle with no room for its particle (in a corner, against the
    // tube) stays and is tried again every step, so its group is gathered only when the
    // particle can go (the room does not depend on the group).
    for (const auto& [neg_h, i] : thick) {
      if (gone[i]) continue;
      Eigen::Vector3d f_B = s_.p_B[i];
      const Eigen::Vector3d c_W = X_W_B * f_B + 0.5 * sp * (X_W_B.linear() * Project(fluid_, body, f_B));
      if (!FreeAt(c_W)) continue;
      group.clear();
      parcels.ForNear(s_.p_B[i], R, [&](int64_t j, double d2) { if (!gone[j]) group.push_back({d2, j}); });
      if (int64_t(group.size()) < M) continue;
      // The M nearest (distinct indices: a strict order, so the same M as a full sort).
      std::partial_sort(group.begin(), group.begin() + M, group.end());
      for (int k = 0; k < M; ++k) gone[group[k].second] = 1;
      add_W.push_back(c_W);
    }
  }

  // The merged parcels' particles, up the wall from the last to join.
  void ReturnPending() {
    if (s_.pending_parcels < M) return;
    Eigen::Vector3d f_B = s_.p_B_pending;
    const Eigen::Vector3d n_W = X_W_B.linear() * Project(fluid_, body, f_B);
    const Eigen::Vector3d up_W = g_W.norm() > 0.0 ? Eigen::Vector3d(-g_W.normalized()) : n_W;
    for (int k = 0; k < kReturnTries && s_.pending_parcels >= M; ++k) {
      const Eigen::Vector3d c_W = X_W_B * f_B + 0.5 * sp * n_W + (0.5 * sp * k) * up_W;
      if (!FreeAt(c_W)) continue;
      // In the pool, not stranded beside it (it would spread back into the film).
      const int most = P.strand_max_neighbours;
      if (particles.CountNear(c_W, h, most, [&](int64_t j) { return !stranded[j] && IsPool(j); }) <= most)
        continue;
      add_W.push_back(c_W);
      s_.pending_parcels -= M;
    }
  }

  // The parcels gone leave the film; the stranded particles leave the liquid and the
  // returned ones join it.
  void Exchange() {
    res.returned_particles = int64_t(add_W.size());
    s_.returned_particles += res.returned_particles;
    int64_t o = 0;
    for (size_t i = 0; i < s_.p_B.size(); ++i)
      if (!gone[i]) {
        s_.p_B[o] = s_.p_B[i];
        s_.thickness_m[o++] = s_.thickness_m[i];
      }
    s_.p_B.resize(o);
    s_.thickness_m.resize(o);
    if (!foot_B.empty() || !add_W.empty())
      ExchangeParticles(liquid_, foot_B.empty() ? std::vector<char>{} : stranded, add_W);
    for (double th : s_.thickness_m) res.max_thickness_m = std::max(res.max_thickness_m, th);
    res.parcels = s_.parcels();
  }

  const WallFilmModel& film_;
  const FluidModel& fluid_;
  WallFilmState& s_;
  FluidState& liquid_;
  const FilmStepInputs& in_;
  const WallFilmParams& P;
  const int body;
  const int M;
  const double v;   // m^3 per parcel
  const double R;   // m, least support
  const double sp;  // m, particle spacing
  const double h;   // m, the liquid's support radius
  const Eigen::Isometry3d X_W_B;
  const Eigen::Isometry3d X_B_W;
  Eigen::Vector3d g_W, g_B;
  ForRange parallel;
  const int64_t n;  // particles
  const std::vector<Eigen::Vector3d> p_W;
  const PointGrid particles;
  std::vector<char> stranded;
  std::vector<int8_t> pool_memo;
  std::vector<Eigen::Vector3d> foot_B;  // the stranded particles, body frame
  std::vector<char> gone;               // parcels leaving the film
  std::vector<Eigen::Vector3d> add_W;   // particles returned to the liquid
  FilmStepResult res;
};

}  // namespace

FilmStepResult StepFilm(const WallFilmModel& film, const FluidModel& fluid, WallFilmState& s,
                        FluidState& liquid, const FilmStepInputs& in) {
  if (!(in.dt_s > 0.0)) throw std::invalid_argument("FilmStepInputs.dt_s must be > 0");
  return FilmStep(film, fluid, s, liquid, in).Run();
}

FilmAccount Account(const WallFilmModel& film, const WallFilmState& s, const FluidState& liquid) {
  const int64_t M = film.params().parcels_per_particle;
  FilmAccount a;
  a.entered = M * (liquid.initial_count + liquid.emitted_count) + s.seeded_parcels;
  a.held = M * (liquid.size() + liquid.removed_count) + s.parcels() + s.pending_parcels + s.removed_parcels;
  a.removed = M * liquid.removed_count + s.removed_parcels;
  return a;
}

}  // namespace ctcr::fluid
