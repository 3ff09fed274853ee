#include "fluid/detail/neighbour_slices.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace ctcr::fluid::detail {
namespace {

// Rows of count[r] neighbours numbered 1000 * (r + 1) + k, one row after the
// other; their offsets in off.
std::vector<int32_t> Rows(const std::vector<int32_t>& count, std::vector<int64_t>* off) {
  std::vector<int32_t> nbr;
  for (size_t r = 0; r < count.size(); ++r) {
    off->push_back(int64_t(nbr.size()));
    for (int32_t k = 0; k < count[r]; ++k) nbr.push_back(1000 * int32_t(r + 1) + k);
  }
  return nbr;
}

// Lanes holding particles first .. first + rows - 1; the rest repeat the first.
std::vector<int32_t> InOrder(int32_t first, int rows) {
  std::vector<int32_t> lanes(kLanes, first);
  for (int r = 0; r < rows; ++r) lanes[r] = first + r;
  return lanes;
}

TEST(SortedLanes, LongestRowsFirstTiesInIndexOrderLastSlicePadded) {
  // Counts of particles 100 .. 110 (a chunk of 11: the second slice has 3 rows).
  std::vector<int32_t> count(111, -1);
  const std::vector<int32_t> c = {5, 9, 5, 0, 9, 7, 5, 12, 1, 9, 5};
  for (size_t t = 0; t < c.size(); ++t) count[100 + t] = c[t];
  std::vector<int32_t> lane(16, -7);
  SortedLanes(count.data(), 100, 111, lane.data());
  const std::vector<int32_t> want = {107, 101, 104, 109, 105, 100, 102, 106,  // 12 9 9 9 7 5 5 5
                                     110, 108, 103, 110, 110, 110, 110, 110};  // 5 1 0, padding
  EXPECT_EQ(lane, want);
}

TEST(SlotIndices, NeighbourKOfRowRIsAtSlotKTimesLanesPlusR) {
  const std::vector<int32_t> count = {3, 0, 5, 1, 2, 5, 4, 3};
  std::vector<int64_t> off;
  const std::vector<int32_t> nbr = Rows(count, &off);
  std::vector<int32_t> slot;
  const int32_t first = 64;
  const std::vector<int32_t> lanes = InOrder(first, kLanes);
  const int32_t width = SlotIndices(nbr.data(), off.data(), count.data(), kLanes, lanes.data(), slot);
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
  std::vector<int64_t> off;
  const std::vector<int32_t> nbr = Rows(count, &off);
  std::vector<int32_t> slot;
  const int32_t first = 16;
  const std::vector<int32_t> lanes = InOrder(first, 3);
  const int32_t width = SlotIndices(nbr.data(), off.data(), count.data(), 3, lanes.data(), slot);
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
  const int32_t first = 8;  // the slice's particles: 8 .. 15, rows in this order
  std::vector<int32_t> count(first + kLanes, 0);
  for (int r = 0; r < kLanes; ++r) count[first + r] = 20 + int32_t(rng() % 20);
  const int n = 40000;
  std::vector<double> x(n);
  for (auto& v : x) v = u(rng);
  std::vector<int32_t> nbr;
  std::vector<float> g;
  std::vector<int64_t> row_start;
  for (int r = 0; r < kLanes; ++r) {
    row_start.push_back(int64_t(nbr.size()));
    for (int32_t k = 0; k < count[first + r]; ++k) {
      nbr.push_back(int32_t(rng() % n));
      g.push_back(float(u(rng)));
    }
  }
  // Lanes longest row first, as the build assigns them.
  int32_t lanes[kLanes];
  SortedLanes(count.data(), first, first + kLanes, lanes);
  int32_t lane_count[kLanes];
  int64_t lane_off[kLanes];
  for (int r = 0; r < kLanes; ++r) {
    lane_count[r] = count[lanes[r]];
    lane_off[r] = row_start[lanes[r] - first];
  }
  std::vector<int32_t> slot;
  const int32_t width = SlotIndices(nbr.data(), lane_off, lane_count, kLanes, lanes, slot);
  // Gradients in slot order; padding -0 (what a zero offset times a negative
  // kernel slope gives).
  std::vector<float> g_slot(slot.size(), -0.0f);
  for (int r = 0; r < kLanes; ++r)
    for (int32_t k = 0; k < lane_count[r]; ++k) g_slot[kLanes * k + r] = g[lane_off[r] + k];
  // As the solver's sweeps do it (pressure_operator.cpp): lane vectors, one slice row at a time.
  const LaneD x_i = GatherLanes(x.data(), lanes);
  LaneD lane{};
  for (int32_t k = 0; k < width; ++k)
    lane += (x_i + GatherLanes(x.data(), &slot[kLanes * k])) * LoadLanes(&g_slot[kLanes * k]);
  for (int r = 0; r < kLanes; ++r) {
    const int32_t i = lanes[r];
    double row = 0.0;
    for (int32_t k = 0; k < count[i]; ++k) {
      const int64_t t = row_start[i - first] + k;
      row += (x[i] + x[nbr[t]]) * g[t];
    }
    EXPECT_EQ(lane[r], row) << "particle " << i;  // exact: the same terms in the same order
  }
}

}  // namespace
}  // namespace ctcr::fluid::detail
