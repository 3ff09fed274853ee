#include "fluid/neighbour_slices.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace ctcr::fluid::detail {
namespace {

// Rows of `rows` particles starting at `first`, each with count[r] neighbours
// numbered 1000 * (r + 1) + k, one row after the other.
std::vector<int32_t> Rows(const std::vector<int32_t>& count) {
  std::vector<int32_t> nbr;
  for (size_t r = 0; r < count.size(); ++r)
    for (int32_t k = 0; k < count[r]; ++k) nbr.push_back(1000 * int32_t(r + 1) + k);
  return nbr;
}

TEST(SlotIndices, NeighbourKOfRowRIsAtSlotKTimesLanesPlusR) {
  const std::vector<int32_t> count = {3, 0, 5, 1, 2, 5, 4, 3};
  const std::vector<int32_t> nbr = Rows(count);
  std::vector<int32_t> slot;
  const int32_t first = 64;
  const int32_t width = SlotIndices(nbr.data(), count.data(), kLanes, first, slot);
  ASSERT_EQ(width, 5);
  ASSERT_EQ(slot.size(), size_t(kLanes * width));
  for (int r = 0; r < kLanes; ++r)
    for (int k = 0; k < width; ++k) {
      const int32_t want = k < count[r] ? 1000 * (r + 1) + k : first + r;  // padding: itself
      EXPECT_EQ(slot[kLanes * k + r], want) << "row " << r << " k " << k;
    }
}

TEST(SlotIndices, LanesPastTheLastParticlePointAtTheSlicesFirst) {
  const std::vector<int32_t> count = {2, 4, 1};  // the last slice: 3 particles
  const std::vector<int32_t> nbr = Rows(count);
  std::vector<int32_t> slot;
  const int32_t first = 16;
  const int32_t width = SlotIndices(nbr.data(), count.data(), 3, first, slot);
  ASSERT_EQ(width, 4);
  for (int r = 3; r < kLanes; ++r)
    for (int k = 0; k < width; ++k) EXPECT_EQ(slot[kLanes * k + r], first);
  EXPECT_EQ(slot[kLanes * 3 + 1], 1000 * 2 + 3);
  EXPECT_EQ(slot[kLanes * 1 + 2], first + 2);
}

TEST(LaneVectors, LoadAndGatherPutValueROfTheirSourceInLaneR) {
  double v[3 * kLanes];
  for (int t = 0; t < 3 * kLanes; ++t) v[t] = 0.5 * t - 3.0;
  float f[kLanes];
  for (int r = 0; r < kLanes; ++r) f[r] = 0.1f * float(r) - 0.3f;
  const int32_t idx[kLanes] = {5, 0, 23, 7, 7, 12, 1, 20};
  const LaneD loaded = LoadLanes(&v[4]), widened = LoadLanes(f), gathered = GatherLanes(v, idx);
  for (int r = 0; r < kLanes; ++r) {
    EXPECT_EQ(loaded[r], v[4 + r]);
    EXPECT_EQ(widened[r], double(f[r]));  // float -> double is exact
    EXPECT_EQ(gathered[r], v[idx[r]]);
  }
}

// The header's claim: summing each lane in slot order, padded terms (weight 0,
// gradient +-0) included, gives the row-by-row sums bit for bit.
TEST(SlotIndices, LaneSumsEqualRowSumsExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<int32_t> count(kLanes);
  for (auto& c : count) c = 20 + int32_t(rng() % 20);
  const int n = 40000;
  std::vector<double> x(n);
  for (auto& v : x) v = u(rng);
  std::vector<int32_t> nbr;
  std::vector<float> g;
  for (int r = 0; r < kLanes; ++r)
    for (int32_t k = 0; k < count[r]; ++k) {
      nbr.push_back(int32_t(rng() % n));
      g.push_back(float(u(rng)));
    }
  std::vector<int32_t> slot;
  const int32_t first = 8;
  const int32_t width = SlotIndices(nbr.data(), count.data(), kLanes, first, slot);
  // Gradients in slot order; padding -0 (what a zero offset times a negative
  // kernel slope gives).
  std::vector<float> g_slot(slot.size(), -0.0f);
  int64_t offset = 0;
  for (int r = 0; r < kLanes; ++r) {
    for (int32_t k = 0; k < count[r]; ++k) g_slot[kLanes * k + r] = g[offset + k];
    offset += count[r];
  }
  // As the sweeps in fluid.cpp do it: lane vectors, one slice row at a time.
  const LaneD x_i = LoadLanes(&x[first]);
  LaneD lane{};
  for (int32_t k = 0; k < width; ++k)
    lane += (x_i + GatherLanes(x.data(), &slot[kLanes * k])) * LoadLanes(&g_slot[kLanes * k]);
  offset = 0;
  for (int r = 0; r < kLanes; ++r) {
    double row = 0.0;
    for (int32_t k = 0; k < count[r]; ++k)
      row += (x[first + r] + x[nbr[offset + k]]) * g[offset + k];
    offset += count[r];
    EXPECT_EQ(lane[r], row) << "row " << r;  // exact: the same terms in the same order
  }
}

}  // namespace
}  // namespace ctcr::fluid::detail
