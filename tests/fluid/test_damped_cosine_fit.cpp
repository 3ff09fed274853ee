#include "fluid/bench/damped_cosine_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ctcr::fluid::bench {
namespace {

// Noise-free, the search refines to round-off; with noise of 10% of the amplitude over
// 10 periods the least-squares frequency scatters by well under 1% (its standard error is
// ~ noise / (amplitude sqrt(samples) T), here ~1e-3 of w).
constexpr double kExactTol = 1e-6;
constexpr double kNoisyTol = 1e-2;

struct Signal {
  std::vector<double> t, y;
};

Signal Make(double w, double lambda, double amp, double phase, double offset, double noise) {
  Signal s;
  unsigned state = 12345u;  // a fixed LCG: the same noise every run
  for (int i = 0; i < 500; ++i) {
    const double t = 1e-3 * (i + 1);
    state = state * 1664525u + 1013904223u;
    const double u = double(state >> 8) / double(1u << 24) - 0.5;  // uniform in [-0.5, 0.5)
    s.t.push_back(t);
    s.y.push_back(offset + amp * std::exp(-lambda * t) * std::cos(w * t + phase) + noise * amp * u);
  }
  return s;
}

TEST(DampedCosineFit, RecoversAnExactSignal) {
  const double w = 125.0, lambda = 4.0;
  const Signal s = Make(w, lambda, 2.0, 0.7, 0.3, 0.0);
  const DampedCosine f = FitDampedCosine(s.t, s.y, 0.25 * w, 4.0 * w, w);
  EXPECT_NEAR(f.omega_rad_per_s / w, 1.0, kExactTol);
  EXPECT_NEAR(f.lambda_per_s / lambda, 1.0, kExactTol);
  EXPECT_NEAR(f.amplitude, 2.0, 2.0 * kExactTol);
  EXPECT_NEAR(f.offset, 0.3, kExactTol);
  EXPECT_NEAR(f.natural_omega(), std::hypot(w, lambda), w * kExactTol);
}

TEST(DampedCosineFit, FindsTheFrequencyThroughNoise) {
  for (double w : {80.0, 160.0, 300.0}) {
    const Signal s = Make(w, 10.0, 1.0, -1.2, -0.5, 0.1);
    const DampedCosine f = FitDampedCosine(s.t, s.y, 0.25 * 125.0, 4.0 * 125.0, 125.0);
    EXPECT_NEAR(f.omega_rad_per_s / w, 1.0, kNoisyTol) << "w = " << w;
  }
}

}  // namespace
}  // namespace ctcr::fluid::bench
