#include "fluid/detail/nearly_sorted.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace ctcr::fluid::detail {
namespace {

using Keyed = std::pair<uint64_t, int64_t>;

// (key, index) pairs as the cell sort has them, keys ascending with `swaps`
// random neighbours exchanged.
std::vector<Keyed> NearlySorted(int n, int swaps, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Keyed> v;
  for (int i = 0; i < n; ++i) v.push_back({uint64_t(i / 3), i});
  for (int s = 0; s < swaps; ++s) {
    const int i = int(rng() % (n - 1));
    std::swap(v[i].first, v[i + 1].first);
  }
  return v;
}

TEST(NearlySortedSort, EqualsStdSortOnANearlySortedVector) {
  std::vector<Keyed> v = NearlySorted(5000, 300, 1), want = v;
  std::sort(want.begin(), want.end());
  NearlySortedSort(v);
  EXPECT_EQ(v, want);
}

TEST(NearlySortedSort, EqualsStdSortWhereItHandsOver) {
  std::vector<Keyed> v = NearlySorted(2000, 0, 2);
  std::reverse(v.begin(), v.end());  // ~n^2/2 moves: far past the insertion budget
  std::vector<Keyed> want = v;
  std::sort(want.begin(), want.end());
  NearlySortedSort(v);
  EXPECT_EQ(v, want);
}

TEST(NearlySortedSort, EmptyAndSingle) {
  std::vector<Keyed> none, one = {{3, 0}};
  NearlySortedSort(none);
  NearlySortedSort(one);
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(one, (std::vector<Keyed>{{3, 0}}));
}

}  // namespace
}  // namespace ctcr::fluid::detail
