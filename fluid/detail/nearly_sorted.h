#pragma once
// Sorting the particles' cell keys, which are nearly sorted from the last
// sub-step (internal to neighbours.cpp; included by its test only).

#include <algorithm>
#include <cstdint>
#include <vector>

namespace ctcr::fluid::detail {

/// Sorts v ascending. Particles change cells a few at a time, so an insertion
/// sort is linear here; past 8 moves per element on average it hands over to
/// std::sort. Measured: std::sort of the 12,000 Bowl keys was 2% of a sub-step
/// (fluid/MEASUREMENTS.md). Elements must be distinct for the order to be unique.
template <class T>
void NearlySortedSort(std::vector<T>& v) {
  const int64_t n = static_cast<int64_t>(v.size());
  int64_t moves = 0;
  for (int64_t i = 1; i < n; ++i) {
    if (!(v[i] < v[i - 1])) continue;
    const T x = v[i];
    int64_t j = i;
    for (; j > 0 && x < v[j - 1]; --j) v[j] = v[j - 1];
    v[j] = x;
    moves += i - j;
    if (moves > 8 * n) {
      std::sort(v.begin(), v.end());
      return;
    }
  }
}

}  // namespace ctcr::fluid::detail
