// The neighbour search's inner step (fluid/detail/neighbour_runs.h): every form gives
// the candidates within the radius, strictly, in run order, without the skipped
// one; the vector form equals the portable loop for every run length, including
// the partial last group of 8.
#include "fluid/detail/neighbour_runs.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace ctcr::fluid::detail {
namespace {

constexpr double kH = 1e-3;  // support radius, m (the 0.5 mm setting's)

struct Candidates {
  std::vector<double> x, y, z;
};

// len candidates in a cube of side 3 h around the origin, a third of them
// within h; one placed exactly at distance h (excluded: the test is strict).
Candidates RandomRun(int len, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.5 * kH, 1.5 * kH);
  Candidates run;
  for (int t = 0; t < len; ++t) {
    run.x.push_back(u(rng));
    run.y.push_back(u(rng));
    run.z.push_back(u(rng));
  }
  if (len > 2) run.x[2] = kH, run.y[2] = 0.0, run.z[2] = 0.0;
  return run;
}

std::vector<int32_t> Expected(const Candidates& run, int32_t j0, int64_t skip) {
  std::vector<int32_t> in;
  for (int64_t t = 0; t < int64_t(run.x.size()); ++t) {
    const double r2 = run.x[t] * run.x[t] + run.y[t] * run.y[t] + run.z[t] * run.z[t];
    if (t != skip && r2 < kH * kH) in.push_back(j0 + int32_t(t));
  }
  return in;
}

TEST(NeighbourRuns, EveryRunLengthAndSkipGivesTheCandidatesWithinTheRadiusInOrder) {
  std::mt19937 rng(11);
  const int32_t j0 = 1000;
  for (int len = 0; len <= 41; ++len) {
    const Candidates run = RandomRun(len, rng);
    for (int64_t skip : {-5, 0, len / 2, len - 1, len}) {
      const std::vector<int32_t> want = Expected(run, j0, skip);
      std::vector<int32_t> portable(len + 8), fastest(len + 8);
      const int64_t m_portable =
          RunNeighboursPortable(len, 0.0, 0.0, 0.0, run.x.data(), run.y.data(), run.z.data(),
                                kH * kH, j0, skip, portable.data());
      const int64_t m_fastest = RunNeighbours(len, 0.0, 0.0, 0.0, run.x.data(), run.y.data(),
                                              run.z.data(), kH * kH, j0, skip, fastest.data());
      portable.resize(m_portable);
      fastest.resize(m_fastest);
      EXPECT_EQ(portable, want) << "len " << len << " skip " << skip;
      EXPECT_EQ(fastest, want) << "len " << len << " skip " << skip;
    }
  }
}

#if defined(__AVX2__)
TEST(NeighbourRuns, CompactionTablePacksTheSetBitsInOrder) {
  for (int k = 0; k < 256; ++k) {
    int m = 0;
    for (int b = 0; b < 8; ++b) {
      if (k >> b & 1) {
        EXPECT_EQ(kCompaction.first[k][m], b) << "mask " << k;
        ++m;
      }
    }
    for (; m < 8; ++m) EXPECT_EQ(kCompaction.first[k][m], 0) << "mask " << k;
  }
}
#endif

}  // namespace
}  // namespace ctcr::fluid::detail
