// Wall film (fluid/wall_film.h): a film on a vertical wall drains as Jeffreys' similarity
// solution h = sqrt(nu x / (g t)); inside a hemispherical bowl as the sphere's similarity
// solution; a stranded particle spreads into the film and parcels that reach the pool
// come back as particles, with the account exact in parcels every step; a sink draws
// the film within its flow cap; a posed body carries its film; bit-identical for any
// thread count; a particle far away changes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "fluid/state_digest.h"
#include "fluid/wall_film.h"
#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

constexpr double kG = 9.81;  // m/s^2, BloodParams' gravity

// A film h0 = 100 um on the wall x = 0 (solid x < 0) over z in [-16, 0] mm, |y| < 4 mm.
struct WallScene {
  std::unique_ptr<FluidModel> fluid;
  std::unique_ptr<WallFilmModel> film;
  WallFilmState state;
  FluidState liquid;
};
constexpr double kH0 = 1.0e-4;   // m, initial film
constexpr double kTop = 0.0;     // m, the film's top edge (the wall above is dry)
constexpr double kLength = 0.016, kHalfWidth = 0.004;  // m

WallScene MakeWallScene(const WallFilmParams& fp = {}) {
  WallScene w;
  FluidParams p = BloodParams();
  RigidBoundaryDesc d{"wall", [](const Eigen::Vector3d& q) { return q.x(); },
                      Eigen::Vector3d(-2e-3, -6e-3, -32e-3), Eigen::Vector3d(3e-3, 6e-3, 4e-3), 5e-4};
  w.fluid = std::make_unique<FluidModel>(p, std::vector<RigidBoundaryDesc>{d});
  w.film = std::make_unique<WallFilmModel>(*w.fluid, 0, fp);
  SeedFilm(*w.film, *w.fluid, w.state, kH0, Eigen::Vector3d(-1e-3, -kHalfWidth, kTop - kLength),
           Eigen::Vector3d(1e-3, kHalfWidth, kTop));
  w.liquid = MakeState(*w.fluid, {});
  return w;
}

// Mean of measured / expected thickness over the film's parcels in `where`.
double MeanRatio(const WallFilmState& s, const std::function<bool(const Eigen::Vector3d&)>& where,
                 const std::function<double(const Eigen::Vector3d&)>& expected, int* count) {
  double sum = 0.0;
  *count = 0;
  for (int64_t i = 0; i < s.parcels(); ++i) {
    if (!where(s.p_B[i])) continue;
    sum += s.thickness_m[i] / expected(s.p_B[i]);
    ++*count;
  }
  return *count ? sum / *count : 0.0;
}

// The seeded film reads its thickness away from its edges (the lattice's mean areal density).
constexpr double kSeedTolerance = 0.03;
// Jeffreys' profile, read over 2 mm bins of the similarity zone (x 3-12 mm at 0.5 s, the
// fan reaching 14.9 mm): the kernel smooths the sqrt's curvature over R = 1 mm.
// Measured: 1.000, 1.005, 1.001, 0.998 over x 4-12 mm (1.029 ... 1.010 when the seeding
// ran half a parcel step past the film's top edge, which moves x's origin).
constexpr double kJeffreysTolerance = 0.03;

TEST(WallFilm, SeededFilmReadsItsThickness) {
  WallScene w = MakeWallScene();
  int count = 0;
  const double r = MeanRatio(w.state, [](const Eigen::Vector3d& p) {
    return std::abs(p.y()) < 2e-3 && p.z() < kTop - 2e-3 && p.z() > kTop - kLength + 2e-3; },
    [](const Eigen::Vector3d&) { return kH0; }, &count);
  EXPECT_GT(count, 500);
  EXPECT_NEAR(r, 1.0, kSeedTolerance);
  for (const auto& p : w.state.p_B) EXPECT_NEAR(p.x(), 0.0, 1e-9);
}

// Along the wall (y, z) projection moves nothing, so every parcel lies in the seeding
// box there: a lattice run past its box's end put a last row up to half a step beyond
// it (above kTop, where the wall is meant to be dry). The nodes fill the box: its
// edges are no more than a step from the outermost parcels.
TEST(WallFilm, SeedsOnlyInsideItsBoxAlongTheWall) {
  const WallScene w = MakeWallScene();
  ASSERT_GT(w.state.parcels(), 0);
  Eigen::Vector3d lo = w.state.p_B.front(), hi = lo;
  for (const auto& p : w.state.p_B) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double step = std::sqrt(w.film->parcel_volume_m3() / kH0);
  EXPECT_GE(lo.y(), -kHalfWidth);
  EXPECT_LE(hi.y(), kHalfWidth);
  EXPECT_GE(lo.z(), kTop - kLength);
  EXPECT_LE(hi.z(), kTop);
  EXPECT_LT(hi.y() - lo.y(), 2 * kHalfWidth);
  EXPECT_GT(hi.y() - lo.y(), 2 * kHalfWidth - 2 * step);
  EXPECT_GT(hi.z() - lo.z(), kLength - 2 * step);
}

TEST(WallFilm, DrainsDownAWallAsJeffreys) {
  WallScene w = MakeWallScene();
  const double nu = w.film->kinematic_viscosity();
  FilmStepInputs in;
  const int steps = 125;  // 0.5 s
  const int64_t parcels0 = w.state.parcels();
  for (int k = 0; k < steps; ++k) {
    const FilmStepResult r = StepFilm(*w.film, *w.fluid, w.state, w.liquid, in);
    ASSERT_EQ(r.parcels, parcels0);
  }
  const double t = steps * in.dt_s;
  ASSERT_GT(kG * kH0 * kH0 * t / nu, 0.0145);  // the fan's front (14.9 mm), below the bins
  for (double x0 = 4e-3; x0 < 12e-3 - 1e-9; x0 += 2e-3) {
    int count = 0;
    const double r = MeanRatio(w.state, [&](const Eigen::Vector3d& p) {
      const double x = kTop - p.z();
      return std::abs(p.y()) < 1.5e-3 && x >= x0 && x < x0 + 2e-3; },
      [&](const Eigen::Vector3d& p) { return std::sqrt(nu * (kTop - p.z()) / (kG * t)); }, &count);
    EXPECT_GT(count, 20) << x0;
    EXPECT_NEAR(r, 1.0, kJeffreysTolerance) << "x " << x0 * 1e3 << " mm";
  }
  for (const auto& p : w.state.p_B) EXPECT_NEAR(p.x(), 0.0, 1e-9);
}

// Inside a sphere of radius a, at polar angle psi from the bottom, a film draining from
// the rim (psi = 90 deg) obeys h_t = (1 / (a sin psi)) d/dpsi (sin psi g sin psi h^3 / (3 nu));
// its similarity solution h = sqrt(a nu / (g t)) H, with sin^2 H^3 = J^(3/2),
// J(psi) = int_psi^(pi/2) sin^(1/3), so H = sqrt(J) / sin^(2/3) psi (near the rim,
// Jeffreys' plane profile; Takagi and Huppert 2010 give the outer sphere's).
double SphereFilmH(double psi) {
  const int n = 400;  // Simpson on [psi, pi/2]
  const double a = psi, b = 0.5 * M_PI, dx = (b - a) / n;
  double sum = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    sum += w * std::cbrt(std::sin(a + k * dx));
  }
  const double J = sum * dx / 3.0;
  return std::sqrt(J) / std::pow(std::sin(psi), 2.0 / 3.0);
}

// Inside the bowl the film reads the similarity solution within this over 10 deg bins at
// psi 40-70 deg, 2 s on (where it is under 0.6 h0: the rim's fan has passed). Measured:
// 0.988, 1.009, 0.996 (seeded up to 88 deg; 1.001, 1.024, 1.039 up to the rim before BowlSdf
// was exact below its top face). Nearer the rim the kernel's one-sided support at the film's
// top edge (2.5 mm, 11 deg, at 8 parcels per particle) reads it thick. How the film starts
// at its top edge moves these by up to 0.05 (seeded up to 85 deg: 0.977, 0.962, 0.955).
constexpr double kSphereTolerance = 0.05;

TEST(WallFilm, ClingsInsideABowlAsTheSpheresSimilaritySolution) {
  FluidParams p = BloodParams();
  const double a = 0.013;
  const BowlSdf bowl{Eigen::Vector3d::Zero(), a};
  RigidBoundaryDesc d{"bowl", bowl, Eigen::Vector3d(-15e-3, -15e-3, -15e-3), Eigen::Vector3d(15e-3, 15e-3, 2e-3), 0.0};
  FluidModel fluid(p, {d});
  WallFilmParams fp;
  fp.parcels_per_particle = 8;  // 6,400 parcels instead of 12,800
  const WallFilmModel film(fluid, 0, fp);
  WallFilmState s;
  const auto psi_of = [&](const Eigen::Vector3d& q) { return std::acos(std::clamp(-q.z() / q.norm(), -1.0, 1.0)); };
  // On the bowl's sphere (not the top face beyond the rim, rho >= a), from 20 deg up to
  // 88 deg: 0.45 mm, two baked cells, below the rim's edge, which the bake rounds.
  SeedFilm(film, fluid, s, kH0, Eigen::Vector3d(-14e-3, -14e-3, -14e-3), Eigen::Vector3d(14e-3, 14e-3, 0.0),
           [&](const Eigen::Vector3d& q) {
             return q.z() < 0.0 && std::hypot(q.x(), q.y()) < a && psi_of(q) > 20.0 * M_PI / 180.0 &&
                    psi_of(q) < 88.0 * M_PI / 180.0;
           });
  FluidState liquid = MakeState(fluid, {});
  const int64_t parcels0 = s.parcels();
  FilmStepInputs in;
  const int steps = 500;  // 2 s
  for (int k = 0; k < steps; ++k) {
    StepFilm(film, fluid, s, liquid, in);
    const FilmAccount acc = Account(film, s, liquid);
    ASSERT_EQ(acc.entered, acc.held) << "step " << k;
  }
  // The film collects at the bottom, where it thickens into particles.
  EXPECT_EQ(Account(film, s, liquid).entered, parcels0);
  EXPECT_GT(s.returned_particles, 0);
  const double t = steps * in.dt_s;
  const double scale = std::sqrt(a * film.kinematic_viscosity() / (kG * t));
  for (double deg = 40.0; deg < 70.0 - 1e-9; deg += 10.0) {
    const double lo = deg * M_PI / 180.0, hi = (deg + 10.0) * M_PI / 180.0;
    ASSERT_LT(scale * SphereFilmH(lo), 0.6 * kH0) << deg;
    int count = 0;
    const double r = MeanRatio(s, [&](const Eigen::Vector3d& q) { return psi_of(q) >= lo && psi_of(q) < hi; },
                               [&](const Eigen::Vector3d& q) { return scale * SphereFilmH(psi_of(q)); }, &count);
    EXPECT_GT(count, 100) << deg;
    EXPECT_NEAR(r, 1.0, kSphereTolerance) << "psi " << deg << " deg";
  }
  for (const auto& q : s.p_B) EXPECT_NEAR(q.norm(), a, 2e-5);  // on the wall (baked at 0.25 mm)
}

// A film on the wall of a box above a pool: coupled to the particles it drains into the
// pool, which takes its volume back as particles.
struct PoolScene {
  testing::BoxScene box;
  std::unique_ptr<WallFilmModel> film;
  WallFilmState state;
};
constexpr double kPoolDepth = 3e-3, kFilmTop = 11e-3;  // m
PoolScene MakePoolScene(int threads = FluidParams{}.thread_count) {
  PoolScene w;
  FluidParams p = BloodParams();
  p.thread_count = threads;
  p.min_particles_for_threads = 0;  // 1,440 particles: on the workers all the same
  w.box = testing::MakeBoxScene(p, Eigen::Vector3d(10e-3, 6e-3, 12e-3),
                                Eigen::Vector3d(10e-3, 6e-3, kPoolDepth));
  RelaxSeededState(*w.box.model, w.box.state);
  w.film = std::make_unique<WallFilmModel>(*w.box.model, 0, WallFilmParams{});
  SeedFilm(*w.film, *w.box.model, w.state, kH0, Eigen::Vector3d(-1e-3, 0.0, 4e-3), Eigen::Vector3d(1e-3, 6e-3, kFilmTop),
           [](const Eigen::Vector3d& q) { return q.x() < 1e-6 && q.y() > 0.5e-3 && q.y() < 5.5e-3; });
  return w;
}

// Above the pool the film is Jeffreys' (the pool's line downstream changes nothing
// upstream): read over 2-6 mm from its top, mid-wall. Measured 1.014 (1.051 when the
// seeding ran half a parcel step above its top edge).
constexpr double kFilmAbovePoolTolerance = 0.04;

// The film left after 0.5 s, of v0. Jeffreys' profile over the whole film leaves 0.51 v0,
// and its side margins can only drain slower: a floor. Measured 0.609; a drainage 20%
// faster or slower (viscosity, gravity along the wall) reads beyond 0.05 of it, and twice
// the viscosity 0.86. (The test asked only v < 0.7 v0.)
constexpr double kDrainedJeffreysFloor = 0.51;
constexpr double kDrainedCeiling = 0.609 + 0.05;

TEST(WallFilm, DrainsIntoThePoolWhichTakesItBackAsParticles) {
  PoolScene w = MakePoolScene();
  FluidModel& fluid = *w.box.model;
  FluidState& liquid = w.box.state;
  const int64_t n0 = liquid.size();
  const double v0 = FilmVolumeM3(*w.film, w.state);
  StepInputs in;
  FilmStepInputs fin;
  const int steps = 125;  // 0.5 s
  for (int k = 0; k < steps; ++k) {
    ASSERT_EQ(Step(fluid, liquid, in).status, FluidStatus::kOk);
    StepFilm(*w.film, fluid, w.state, liquid, fin);
    const FilmAccount acc = Account(*w.film, w.state, liquid);
    ASSERT_EQ(acc.entered, acc.held) << "step " << k;
    ASSERT_EQ(liquid.size(), n0 - w.state.absorbed_particles + w.state.returned_particles);
  }
  const double nu = w.film->kinematic_viscosity(), t = steps * fin.dt_s;
  int count = 0;
  const double r = MeanRatio(w.state, [](const Eigen::Vector3d& q) {
    const double x = kFilmTop - q.z();
    return std::abs(q.y() - 3e-3) < 1e-3 && x >= 2e-3 && x < 6e-3; },
    [&](const Eigen::Vector3d& q) { return std::sqrt(nu * (kFilmTop - q.z()) / (kG * t)); }, &count);
  EXPECT_GT(count, 40);  // 49 parcels: a mean, not a few
  EXPECT_NEAR(r, 1.0, kFilmAbovePoolTolerance);
  const double v = FilmVolumeM3(*w.film, w.state);
  EXPECT_GE(v / v0, kDrainedJeffreysFloor);
  EXPECT_LE(v / v0, kDrainedCeiling);
  // What left the film is in the pool, as whole particles but for the pending ones.
  EXPECT_GE(w.state.returned_particles, int64_t((v0 - v) / fluid.particle_volume_m3()) - 1);
  EXPECT_LT(w.state.pending_parcels, 2 * w.film->params().parcels_per_particle);
  EXPECT_LE(w.state.absorbed_particles, w.state.returned_particles / 4);  // no churn
  for (int64_t i = 0; i < liquid.size(); ++i) ASSERT_GT(w.box.box(liquid.position(i)), 0.0);
}

// The film's loops run on the fluid's workers in fixed chunks, each writing its own
// entries, and the rest in a fixed order: with the fluid it stays bit-identical whatever
// the fluid's thread count.
TEST(WallFilm, BitIdenticalForAnyThreadCount) {
  PoolScene a = MakePoolScene(1), b = MakePoolScene(2);
  StepInputs in;
  FilmStepInputs fin;
  for (int k = 0; k < 50; ++k) {  // 0.2 s: the film reaches the pool at ~0.1 s
    for (PoolScene* w : {&a, &b}) {
      ASSERT_EQ(Step(*w->box.model, w->box.state, in).status, FluidStatus::kOk);
      StepFilm(*w->film, *w->box.model, w->state, w->box.state, fin);
    }
  }
  EXPECT_EQ(StateDigest(a.box.state), StateDigest(b.box.state));
  ASSERT_EQ(a.state.parcels(), b.state.parcels());
  EXPECT_GT(a.state.returned_particles, 0);
  for (int64_t i = 0; i < a.state.parcels(); ++i) ASSERT_EQ(a.state.p_B[i], b.state.p_B[i]) << i;
  EXPECT_EQ(a.state.thickness_m, b.state.thickness_m);
}

// The film's neighbour queries keep a table of every cell in their points' box, unless
// the box is mostly empty (a particle far from the rest), where they search the sorted
// cells instead. Both visit the same points in the same order: one particle 0.3 m off
// along each axis (out of everything's reach; its box has 2.7e7 cells of 1 mm against
// the table's limit of about 3.5e5 here) leaves every step's film and liquid as they were.
TEST(WallFilm, AFarParticleChangesNothing) {
  PoolScene a = MakePoolScene(), b = MakePoolScene();
  ExchangeParticles(b.box.state, {}, {Eigen::Vector3d(0.3, 0.3, 0.3)});
  FilmStepInputs fin;
  for (int k = 0; k < 50; ++k) {  // film steps alone: the film reaches the pool at ~0.1 s
    StepFilm(*a.film, *a.box.model, a.state, a.box.state, fin);
    StepFilm(*b.film, *b.box.model, b.state, b.box.state, fin);
  }
  EXPECT_GT(a.state.returned_particles, 0);
  EXPECT_EQ(a.state.absorbed_particles, b.state.absorbed_particles);
  EXPECT_EQ(a.state.returned_particles, b.state.returned_particles);
  EXPECT_EQ(a.state.p_B, b.state.p_B);
  EXPECT_EQ(a.state.thickness_m, b.state.thickness_m);
  // b's liquid is a's with the far one among it (returned particles come after it).
  std::vector<Eigen::Vector3d> rest;
  for (int64_t i = 0; i < b.box.state.size(); ++i)
    if (b.box.state.position(i).z() < 0.2) rest.push_back(b.box.state.position(i));
  ASSERT_EQ(int64_t(rest.size()), a.box.state.size());
  for (int64_t i = 0; i < a.box.state.size(); ++i) ASSERT_EQ(a.box.state.position(i), rest[i]) << i;
}

// A stranded particle's disc of the deposit thickness h, its parcels' mean thickness as the
// film reads it: 0.739 h measured (16 parcels on Vogel's spiral; the smoothing reads the
// rim thinner). Its volume is exact (below), so this checks the spread: a disc radius 10%
// off changes its area, and the mean, by about 20%. (The band was 0.5-2 h.)
constexpr double kDepositMeanRatio = 0.739;
constexpr double kDepositMeanTol = 0.07;

TEST(WallFilm, AStrandedParticleSpreadsIntoTheFilmAndAPoolStays) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 8e-3, 8e-3), Eigen::Vector3d(3e-3, 3e-3, 1.5e-3));
  const int64_t pool = sc.state.size();
  const Eigen::Vector3d drop(6e-3, 6e-3, 0.5 * p.particle_spacing_m);  // alone on the floor
  ExchangeParticles(sc.state, {}, {drop});
  ++sc.state.initial_count;
  const WallFilmModel film(*sc.model, 0, WallFilmParams{});
  WallFilmState s;
  const FilmStepResult r = StepFilm(film, *sc.model, s, sc.state, FilmStepInputs{});
  EXPECT_EQ(r.absorbed_particles, 1);
  EXPECT_EQ(sc.state.size(), pool);
  ASSERT_EQ(s.parcels(), film.params().parcels_per_particle);
  for (const auto& q : s.p_B) {
    EXPECT_NEAR(q.z(), 0.0, 1e-9);                       // on the floor
    EXPECT_LT((q - Eigen::Vector3d(drop.x(), drop.y(), 0.0)).norm(), 1e-3);  // around its foot
  }
  // Spread to the deposit thickness: the disc's mean (its centre reads more, its rim less).
  double mean = 0.0;
  for (double th : s.thickness_m) mean += th / s.parcels();
  EXPECT_NEAR(mean / film.params().deposit_thickness_m, kDepositMeanRatio, kDepositMeanTol);
  const FilmAccount acc = Account(film, s, sc.state);
  EXPECT_EQ(acc.entered, acc.held);
  EXPECT_EQ(FilmVolumeM3(film, s), sc.model->particle_volume_m3());
  // Beside a capsule (the tube over it) a lone particle stays: the tube takes its
  // neighbours' place, and its sink is there to draw it.
  const Eigen::Vector3d drop2(6e-3, 2e-3, 0.5 * p.particle_spacing_m);
  ExchangeParticles(sc.state, {}, {drop2});
  ++sc.state.initial_count;
  FilmStepInputs in;
  Capsule tube;
  tube.a_W = drop2 + Eigen::Vector3d(0, 0, 1.2e-3);
  tube.b_W = drop2 + Eigen::Vector3d(0, 0, 5e-3);
  tube.radius_m = 0.5e-3;  // its surface 0.7 mm over the particle
  in.capsules = {tube};
  EXPECT_EQ(StepFilm(film, *sc.model, s, sc.state, in).absorbed_particles, 0);
  EXPECT_EQ(sc.state.size(), pool + 1);
}

TEST(WallFilm, ASinkDrawsTheFilmWithinItsFlowCap) {
  WallScene w = MakeWallScene();
  Sink sink;
  sink.position_W = Eigen::Vector3d(0.3e-3, 0.0, -8e-3);  // its mouth 0.3 mm off the wet wall
  sink.capture_radius_m = 1e-3;
  sink.flow_cap_m3_per_s = 2e-8;  // 0.02 mL/s: 10 parcels per 4 ms step
  FilmStepInputs in;
  in.sinks = {sink};
  const int64_t cap = int64_t(std::floor(sink.flow_cap_m3_per_s * in.dt_s / w.film->parcel_volume_m3()));
  ASSERT_EQ(cap, 10);
  int64_t total = 0;
  for (int k = 0; k < 10; ++k) {
    const FilmStepResult r = StepFilm(*w.film, *w.fluid, w.state, w.liquid, in);
    EXPECT_LE(r.removed_parcels, cap);
    // The zone's disc on the wall (0.95 mm) holds ~36 parcels: it gives the cap until it
    // is empty, then what the film brings from above, about one parcel per step.
    if (k < 3) {
      EXPECT_EQ(r.removed_parcels, cap) << k;
    }
    total += r.removed_parcels;
  }
  EXPECT_LT(total, 6 * cap);
  // The particles it took this step come first: a sink that took Q dt of them takes no film.
  in.sink_particles_this_step = 1;  // 16 parcels' worth, over the cap
  EXPECT_EQ(StepFilm(*w.film, *w.fluid, w.state, w.liquid, in).removed_parcels, 0);
  // Out of reach: nothing.
  in.sink_particles_this_step = 0;
  in.sinks[0].position_W.x() = 2e-3;
  EXPECT_EQ(StepFilm(*w.film, *w.fluid, w.state, w.liquid, in).removed_parcels, 0);
  const FilmAccount acc = Account(*w.film, w.state, w.liquid);
  EXPECT_EQ(acc.entered, acc.held);
  EXPECT_EQ(acc.removed, total);
}

// The film rides with its body: posed by a turn about the vertical and a shift, the wall
// film drains exactly as at rest, in the body frame.
TEST(WallFilm, APosedBodyCarriesItsFilm) {
  WallScene a = MakeWallScene(), b = MakeWallScene();
  FilmStepInputs in_a, in_b;
  in_b.pose.X_W_body = Eigen::Translation3d(0.01, -0.02, 0.005) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  for (int k = 0; k < 25; ++k) {
    StepFilm(*a.film, *a.fluid, a.state, a.liquid, in_a);
    StepFilm(*b.film, *b.fluid, b.state, b.liquid, in_b);
  }
  ASSERT_EQ(a.state.parcels(), b.state.parcels());
  double worst = 0.0;
  for (int64_t i = 0; i < a.state.parcels(); ++i) worst = std::max(worst, (a.state.p_B[i] - b.state.p_B[i]).norm());
  EXPECT_LT(worst, 1e-12);  // rounding of the turned gravity only
  // Turned on its side (wall normal up), the film lies on a floor and stays.
  WallScene c = MakeWallScene();
  FilmStepInputs in_c;
  in_c.pose.X_W_body = Eigen::Isometry3d(Eigen::AngleAxisd(-0.5 * M_PI, Eigen::Vector3d::UnitY()));
  const auto before = c.state.p_B;
  for (int k = 0; k < 25; ++k) StepFilm(*c.film, *c.fluid, c.state, c.liquid, in_c);
  worst = 0.0;
  for (int64_t i = 0; i < c.state.parcels(); ++i) worst = std::max(worst, (c.state.p_B[i] - before[i]).norm());
  EXPECT_LT(worst, 1e-9);
}

TEST(WallFilm, BadParametersAreRejectedByName) {
  const FluidModel fluid(BloodParams(), {});
  WallFilmParams p;
  EXPECT_THROW(WallFilmModel(fluid, 0, p), std::invalid_argument);  // no body 0
  const auto sc = testing::MakeBoxScene(BloodParams(), Eigen::Vector3d(4e-3, 4e-3, 4e-3), Eigen::Vector3d(4e-3, 4e-3, 1e-3));
  p.deposit_thickness_m = 2e-4;  // over half of max_thickness_m
  try {
    WallFilmModel(*sc.model, 0, p);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("deposit_thickness_m"), std::string::npos) << e.what();
  }
  p = WallFilmParams{};
  p.kernel_spacings = 0.5;
  try {
    WallFilmModel(*sc.model, 0, p);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kernel_spacings"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ctcr::fluid
