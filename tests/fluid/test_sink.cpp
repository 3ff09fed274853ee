// Suction sink: removal follows the flow cap while submerged, nothing in air; a fading
// capture leaves over sink_fade_substeps sub-steps, weighs its mass fraction meanwhile
// and is not shot out by the pressure solves. Source (a bleeding point, sink.h too): it
// emits at its rate into free space, waits while its mouth is full, and the count of
// particles stays exact: initial + emitted = present + removed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "fluid/kernels.h"
#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// The particle nearest p_W (the first of equals).
int64_t Nearest(const FluidState& s, const Eigen::Vector3d& p_W) {
  int64_t best = 0;
  for (int64_t i = 1; i < s.size(); ++i)
    if ((s.position(i) - p_W).norm() < (s.position(best) - p_W).norm()) best = i;
  return best;
}

TEST(Sink, RemovesFlowCapIntegralWhileSubmerged) {
  FluidParams p = BloodParams();
  p.sink_fade_substeps = 1;  // removed whole at capture; the fading sink is tested below
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(6e-3, 6e-3, 8e-3), Eigen::Vector3d(6e-3, 6e-3, 4e-3));
  const int64_t n0 = sc.state.size();
  Sink sink;
  sink.position_W = Eigen::Vector3d(3e-3, 3e-3, 2e-3);  // 2 mm under the surface
  sink.axis_W = -Eigen::Vector3d::UnitZ();
  sink.flow_cap_m3_per_s = 2e-7;                        // 0.2 mL/s: 1600 particles/s
  StepInputs in;
  in.dt_s = 0.004;
  in.sinks = {sink};
  const int steps = 15;
  for (int k = 0; k < steps; ++k) {
    const int64_t before = sc.state.size();
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    // The work count sums each sub-step's particles at its start: the first sub-step
    // holds all of them, the later ones at least what is left at the end.
    EXPECT_LE(r.particle_substeps, before * r.substeps);
    EXPECT_GE(r.particle_substeps, before + int64_t(sc.state.size()) * (r.substeps - 1));
    // Never more than Q dt per world step (plus the one particle of carried budget).
    EXPECT_LE(r.removed_this_step, std::floor(sink.flow_cap_m3_per_s * in.dt_s / sc.model->particle_volume_m3()) + 1);
    EXPECT_EQ(int64_t(sc.state.density_kg_per_m3.size()), sc.state.size()) << "step " << k;
  }
  ASSERT_GT(sc.state.removed_count, 0);
  const double expected = sink.flow_cap_m3_per_s * steps * in.dt_s / sc.model->particle_volume_m3();
  // The budget is whole particles: removal lags the integral by under one particle.
  EXPECT_LE(double(sc.state.removed_count), expected + 1e-9);
  EXPECT_GE(double(sc.state.removed_count), expected - 1.0);
  EXPECT_EQ(sc.state.initial_count, sc.state.size() + sc.state.removed_count);
  EXPECT_EQ(n0, sc.state.size() + sc.state.removed_count);
}

TEST(Sink, RemovesNothingInAir) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(6e-3, 6e-3, 8e-3), Eigen::Vector3d(6e-3, 6e-3, 2e-3));
  const int64_t n0 = sc.state.size();
  Sink sink;
  sink.position_W = Eigen::Vector3d(3e-3, 3e-3, 6e-3);  // 4 mm above the surface
  sink.flow_cap_m3_per_s = 2e-7;
  StepInputs in;
  in.dt_s = 0.004;
  in.sinks = {sink};
  for (int k = 0; k < 10; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    EXPECT_EQ(r.particle_substeps, n0 * r.substeps);
  }
  EXPECT_EQ(sc.state.removed_count, 0);
  EXPECT_EQ(sc.state.size(), n0);
}

TEST(Sink, FadingCaptureLeavesOverFadeSubstepsAndAccountingStaysExact) {
  FluidParams p = BloodParams();
  p.sink_fade_substeps = 5;
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(6e-3, 6e-3, 8e-3), Eigen::Vector3d(6e-3, 6e-3, 4e-3));
  const int64_t n0 = sc.state.size();
  Sink sink;
  sink.position_W = Eigen::Vector3d(3e-3, 3e-3, 2e-3);
  sink.axis_W = -Eigen::Vector3d::UnitZ();
  sink.flow_cap_m3_per_s = 2e-7;
  StepInputs in;
  in.dt_s = 0.004;
  in.sinks = {sink};
  const int steps = 15;
  int64_t most_leaving = 0;
  int64_t captured_before = 0;
  for (int k = 0; k < steps; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    // Exact in particles: a leaving particle is still present until its mass is gone.
    EXPECT_EQ(n0, sc.state.size() + sc.state.removed_count);
    const auto& f = sc.state.mass_fraction;
    // Never more captured than Q dt per world step (plus the one of carried budget).
    const int64_t captured_now =
        sc.state.removed_count + std::count_if(f.begin(), f.end(), [](double fi) { return fi < 1.0; });
    EXPECT_LE(captured_now - captured_before,
              std::floor(sink.flow_cap_m3_per_s * in.dt_s / sc.model->particle_volume_m3()) + 1);
    captured_before = captured_now;
    ASSERT_TRUE(f.empty() || int64_t(f.size()) == sc.state.size());
    for (double fi : f) {
      // 1, or one of 4/5 ... 1/5 (repeated subtraction: rounding only).
      const double left = fi * p.sink_fade_substeps;
      EXPECT_NEAR(left, std::round(left), 1e-9);
      EXPECT_GE(std::round(left), 1.0);
      EXPECT_LE(fi, 1.0);
    }
    most_leaving = std::max<int64_t>(
        most_leaving, std::count_if(f.begin(), f.end(), [](double fi) { return fi < 1.0; }));
  }
  EXPECT_GT(most_leaving, 0) << "the capture must fade, not remove at once";
  // Captured = removed + leaving follows the flow cap exactly as whole removal does.
  const auto leaving = std::count_if(sc.state.mass_fraction.begin(), sc.state.mass_fraction.end(),
                                     [](double fi) { return fi < 1.0; });
  const double captured = double(sc.state.removed_count + leaving);
  const double expected = sink.flow_cap_m3_per_s * steps * in.dt_s / sc.model->particle_volume_m3();
  EXPECT_LE(captured, expected + 1e-9);
  EXPECT_GE(captured, expected - 1.0);
  // With the mouth closed, what is leaving is gone within fade - 1 sub-steps, and nothing more.
  in.sinks[0].enabled = false;
  const StepResult r = Step(*sc.model, sc.state, in);
  ASSERT_GE(r.substeps, p.sink_fade_substeps - 1);
  EXPECT_TRUE(sc.state.mass_fraction.empty());
  EXPECT_EQ(double(sc.state.removed_count), captured);
  EXPECT_EQ(n0, sc.state.size() + sc.state.removed_count);
}

TEST(Sink, ALeavingParticleWeighsItsMassFraction) {
  // Two copies of a pool at rest; in one a particle weighs half. One sub-step forms the
  // densities at the start positions (in the sort's order, the same in both): they differ
  // by half its kernel weight at itself and at each neighbour, and nowhere else.
  constexpr double kFraction = 0.5;
  // Sums of ~50 terms of ~1e3 kg/m^3 in double: round-off, 1e-12 relative.
  constexpr double kDensityTolKgPerM3 = 1e-9;
  FluidParams p = BloodParams();
  p.sink_fade_substeps = 1000;  // the light particle stays through the step
  auto a = testing::MakeBoxScene(p, Eigen::Vector3d(4e-3, 4e-3, 4e-3), Eigen::Vector3d(4e-3, 4e-3, 2e-3));
  auto b = testing::MakeBoxScene(p, Eigen::Vector3d(4e-3, 4e-3, 4e-3), Eigen::Vector3d(4e-3, 4e-3, 2e-3));
  const int64_t n = a.state.size();
  // The particle nearest the pool's centre: a full neighbourhood.
  const int64_t light = Nearest(a.state, Eigen::Vector3d(2e-3, 2e-3, 1e-3));
  const Eigen::Vector3d p_light = a.state.position(light);
  a.state.mass_fraction.assign(n, 1.0);
  a.state.mass_fraction[light] = kFraction;
  const CubicKernel kernel(a.model->support_radius_m());
  const double m = a.model->particle_mass_kg();
  double expected_sum = 0.0;  // over the start positions
  int64_t within = 0;         // the light particle and its neighbours
  for (int64_t i = 0; i < n; ++i) {
    const double d = (1.0 - kFraction) * m * kernel.W((a.state.position(i) - p_light).norm());
    expected_sum -= d;
    if (d > kDensityTolKgPerM3) ++within;  // not those at the support's edge (W ~ 0)
  }
  StepInputs in;
  in.dt_s = 1e-4;  // one sub-step
  const StepResult ra = Step(*a.model, a.state, in), rb = Step(*b.model, b.state, in);
  ASSERT_EQ(ra.status, FluidStatus::kOk) << ra.message;
  ASSERT_EQ(rb.status, FluidStatus::kOk) << rb.message;
  ASSERT_EQ(ra.substeps, 1);
  double sum = 0.0, largest = 0.0;
  int64_t changed = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double d = a.state.density_kg_per_m3[i] - b.state.density_kg_per_m3[i];
    sum += d;
    if (std::abs(d) > kDensityTolKgPerM3) ++changed;
    largest = std::max(largest, std::abs(d));
  }
  EXPECT_NEAR(sum, expected_sum, kDensityTolKgPerM3 * within);
  EXPECT_NEAR(largest, (1.0 - kFraction) * m * kernel.W(0.0), kDensityTolKgPerM3);  // itself
  EXPECT_EQ(changed, within);
  EXPECT_GT(within, 20);
  // And it faded by one step of 1/1000 meanwhile.
  EXPECT_EQ(std::count_if(a.state.mass_fraction.begin(), a.state.mass_fraction.end(),
                          [&](double f) { return f == kFraction - 1.0 / p.sink_fade_substeps; }),
            1);
}

// The sub-step's densities follow the particles a sink removes: one sub-step from the same
// pool with and without a sink forms the same densities (in the same sorted order), and
// the sink's are the others less the removed particles' rows.
TEST(Sink, DensityColumnStaysAlignedWhenParticlesAreRemoved) {
  FluidParams p = BloodParams();
  p.sink_fade_substeps = 1;  // removed in the sub-step that captures them
  auto a = testing::MakeBoxScene(p, Eigen::Vector3d(4e-3, 4e-3, 4e-3), Eigen::Vector3d(4e-3, 4e-3, 2e-3));
  auto b = testing::MakeBoxScene(p, Eigen::Vector3d(4e-3, 4e-3, 4e-3), Eigen::Vector3d(4e-3, 4e-3, 2e-3));
  Sink sink;
  sink.position_W = Eigen::Vector3d(2e-3, 2e-3, 1e-3);
  sink.flow_cap_m3_per_s = 1e-6;  // 8 particles in the 1 ms sub-step
  StepInputs in;
  in.dt_s = 1e-3;  // one sub-step (dt_max_s)
  const StepResult rb = Step(*b.model, b.state, in);
  in.sinks = {sink};
  const StepResult ra = Step(*a.model, a.state, in);
  ASSERT_EQ(ra.status, FluidStatus::kOk) << ra.message;
  ASSERT_EQ(rb.status, FluidStatus::kOk) << rb.message;
  ASSERT_EQ(ra.substeps, 1);
  ASSERT_GT(ra.removed_this_step, 0);
  const auto& da = a.state.density_kg_per_m3;
  const auto& db = b.state.density_kg_per_m3;
  ASSERT_EQ(int64_t(da.size()), a.state.size());
  ASSERT_EQ(int64_t(db.size()), b.state.size());
  // da is db with removed_this_step rows left out, the rest in order.
  size_t j = 0;
  int64_t skipped = 0;
  for (double d : da) {
    while (j < db.size() && db[j] != d) ++j, ++skipped;
    ASSERT_LT(j, db.size()) << "a density of the sink's pool is not the other's next one";
    ++j;
  }
  skipped += int64_t(db.size() - j);
  EXPECT_EQ(skipped, ra.removed_this_step);
}

// The pool of the tests above, at rest without gravity, its particles converging on
// the one nearest the floor's centre at 20 mm/s per mm; that one weighs `fraction`.
// Returns the fastest speed after one sub-step.
double FastestAfterConvergingOn(double fraction) {
  FluidParams p = BloodParams();
  p.sink_fade_substeps = 1000;  // it stays light through the step
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(4e-3, 4e-3, 4e-3), Eigen::Vector3d(4e-3, 4e-3, 2e-3));
  const int64_t n = sc.state.size();
  const int64_t light = Nearest(sc.state, Eigen::Vector3d(2e-3, 2e-3, 0.0));  // on the floor
  const Eigen::Vector3d p_light = sc.state.position(light);
  sc.state.mass_fraction.assign(n, 1.0);
  sc.state.mass_fraction[light] = fraction;
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d v = i == light ? Eigen::Vector3d(0.01, 0.0, -0.02)  // m/s, into the floor
                                         : Eigen::Vector3d(-20.0 * (sc.state.position(i) - p_light));
    sc.state.vx[i] = v.x(); sc.state.vy[i] = v.y(); sc.state.vz[i] = v.z();
  }
  StepInputs in;
  in.dt_s = 1e-3;
  in.gravity_scale = 0.0;
  const StepResult r = Step(*sc.model, sc.state, in);
  EXPECT_EQ(r.status, FluidStatus::kOk) << r.message;
  EXPECT_EQ(r.substeps, 1);
  return r.max_speed_m_per_s;
}

TEST(Sink, ALeavingParticleIsNotShotOutByTheSolve) {
  // As an unknown of the pressure solves, a leaving particle's column scales with its
  // mass fraction and its row does not; beside a wall that gave one 100x the bulk's
  // pressure and blew a coarse trial up (fluid/MEASUREMENTS.md). So it holds no pressure and
  // its neighbours' carry it: at fractions 1/8 and 1/20 the fastest particle reads 1.3x
  // the all-full pool's; as an unknown, 4.7x and 3.4x.
  constexpr double kSpeedRatioBound = 2.0;
  const double full = FastestAfterConvergingOn(1.0);
  ASSERT_GT(full, 0.02);  // m/s: the converging field itself
  for (double fraction : {0.125, 0.05})
    EXPECT_LT(FastestAfterConvergingOn(fraction), kSpeedRatioBound * full) << "fraction " << fraction;
}

// A source 5 mm above a shallow pool, pointing down: what it emits falls away before its
// turn at the same mouth point comes again (13 points, 0.8 particles per ms), so nothing
// blocks it and it emits its rate's integral, short of it by under one particle.
TEST(Source, EmitsItsRateIntoFreeSpaceAndTheCountStaysExact) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 8e-3, 10e-3), Eigen::Vector3d(8e-3, 8e-3, 1.5e-3));
  const int64_t n0 = sc.state.size();
  Source src;
  src.position_W = Eigen::Vector3d(4e-3, 4e-3, 6.5e-3);
  src.direction_W = -Eigen::Vector3d::UnitZ();
  src.radius_m = 1e-3;
  src.speed_m_per_s = 0.05;
  src.rate_m3_per_s = 1e-7;  // 0.1 mL/s: 800 particles/s at 0.5 mm
  StepInputs in;
  in.dt_s = 0.004;
  in.sources = {src};
  const double per_step = src.rate_m3_per_s * in.dt_s / sc.model->particle_volume_m3();
  const int steps = 40;
  for (int k = 0; k < steps; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    EXPECT_LE(double(r.emitted_this_step), std::floor(per_step) + 1.0);
    for (int64_t i = 0; i < sc.state.size(); ++i) ASSERT_GT(sc.box(sc.state.position(i)), 0.0);
    // One density per particle; NaN for those emitted after the last sub-step's start.
    ASSERT_EQ(int64_t(sc.state.density_kg_per_m3.size()), sc.state.size()) << "step " << k;
    EXPECT_TRUE(std::isfinite(sc.state.density_kg_per_m3.front()));
  }
  const double expected = per_step * steps;  // 128 particles
  EXPECT_LE(double(sc.state.emitted_count), expected + 1e-9);
  EXPECT_GE(double(sc.state.emitted_count), expected - 1.0);
  EXPECT_EQ(sc.state.initial_count, n0);
  EXPECT_EQ(sc.state.initial_count + sc.state.emitted_count, sc.state.size() + sc.state.removed_count);
}

// A source inside a pool at rest, its mouth points on the pool's lattice: every point has
// a particle closer than 0.9 spacings, so it emits nothing, and its budget stops at one
// particle per mouth point instead of bursting out later.
TEST(Source, WaitsWhileItsMouthIsFull) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 8e-3, 8e-3), Eigen::Vector3d(8e-3, 8e-3, 5e-3));
  Source src;
  src.position_W = sc.state.position(Nearest(sc.state, Eigen::Vector3d(4e-3, 4e-3, 2.5e-3)));
  src.direction_W = Eigen::Vector3d::UnitZ();
  src.radius_m = 1e-3;  // 13 mouth points at 0.5 mm
  src.rate_m3_per_s = 1e-6;
  StepInputs in;
  in.dt_s = 0.004;
  in.sources = {src};
  for (int k = 0; k < 10; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    EXPECT_EQ(r.emitted_this_step, 0);
  }
  EXPECT_EQ(sc.state.emitted_count, 0);
  ASSERT_EQ(sc.state.source_budget.size(), 1u);
  EXPECT_LE(sc.state.source_budget[0], 13.0);
  EXPECT_GE(sc.state.source_budget[0], 13.0);  // saturated: 1e-6 m^3/s is 32 particles a step
}

// Step refuses an enabled sink or source with a field outside its range, and names it.
// Disabled ones are not read, and pass as they are.
TEST(SinkAndSource, StepRefusesFieldsOutsideTheirRangesAndNamesThem) {
  auto sc = testing::MakeBoxScene(BloodParams(), Eigen::Vector3d(3e-3, 3e-3, 3e-3),
                                  Eigen::Vector3d(3e-3, 3e-3, 1e-3));
  auto expect_refused = [&](const StepInputs& in, const std::string& field) {
    try {
      Step(*sc.model, sc.state, in);
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const std::pair<const char*, void (*)(Sink&)> sinks[] = {
      {"sinks[0].position_W", [](Sink& k) { k.position_W.x() = std::numeric_limits<double>::quiet_NaN(); }},
      {"sinks[0].axis_W", [](Sink& k) { k.axis_W.setZero(); }},
      {"sinks[0].axis_W", [](Sink& k) { k.axis_W.z() = std::numeric_limits<double>::infinity(); }},
      {"sinks[0].mouth_radius_m", [](Sink& k) { k.mouth_radius_m = 0.0; }},
      {"sinks[0].capture_radius_m", [](Sink& k) { k.capture_radius_m = -1e-3; }},
      {"sinks[0].flow_cap_m3_per_s", [](Sink& k) { k.flow_cap_m3_per_s = -1e-7; }},
  };
  for (const auto& [field, spoil] : sinks) {
    StepInputs in;
    in.sinks = {Sink{}};
    spoil(in.sinks[0]);
    expect_refused(in, field);
    in.sinks[0].enabled = false;
    EXPECT_NO_THROW(Step(*sc.model, sc.state, in)) << field << " of a disabled sink";
  }
  const std::pair<const char*, void (*)(Source&)> sources[] = {
      {"sources[0].position_W", [](Source& s) { s.position_W.y() = std::numeric_limits<double>::infinity(); }},
      {"sources[0].direction_W", [](Source& s) { s.direction_W.setZero(); }},
      {"sources[0].direction_W", [](Source& s) { s.direction_W.x() = std::numeric_limits<double>::quiet_NaN(); }},
      {"sources[0].radius_m", [](Source& s) { s.radius_m = 0.0; }},
      {"sources[0].rate_m3_per_s", [](Source& s) { s.rate_m3_per_s = -1e-9; }},
      {"sources[0].speed_m_per_s", [](Source& s) { s.speed_m_per_s = -0.01; }},
  };
  for (const auto& [field, spoil] : sources) {
    StepInputs in;
    in.sources = {Source{}};
    in.sources[0].position_W = Eigen::Vector3d(1.5e-3, 1.5e-3, 2.5e-3);
    spoil(in.sources[0]);
    expect_refused(in, field);
    in.sources[0].enabled = false;
    EXPECT_NO_THROW(Step(*sc.model, sc.state, in)) << field << " of a disabled source";
  }
  // The bounds themselves pass: a closed mouth (no flow), a source at rate or speed 0.
  StepInputs in;
  in.sinks = {Sink{}};
  in.sinks[0].flow_cap_m3_per_s = 0.0;
  in.sources = {Source{}};
  in.sources[0].position_W = Eigen::Vector3d(1.5e-3, 1.5e-3, 2.5e-3);
  in.sources[0].rate_m3_per_s = 0.0;
  in.sources[0].speed_m_per_s = 0.0;
  EXPECT_NO_THROW(Step(*sc.model, sc.state, in));
}

}  // namespace
}  // namespace ctcr::fluid
