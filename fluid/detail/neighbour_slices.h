#pragma once
// Neighbour lists stored in slices of kLanes particles (internal to the solver, detail/solver.h;
// included by its test only).
//
// Sliced ELLPACK ("SELL-C" with C = kLanes, Kreutzer et al. 2014): slot
// k * kLanes + r of a slice holds neighbour k of the particle in lane r. A sweep
// then walks kLanes rows at once with contiguous loads and vectorises it
// across particles, each lane summing its own row in list order: the sums equal
// the row-by-row loop's bit for bit. Row by row, the sweeps were scalar (a
// floating-point sum over one row is not reassociated) at about 3 cycles per
// neighbour (measured: fluid/MEASUREMENTS.md).
// Within each work chunk the particles are assigned to lanes longest row first
// ("SELL-C-sigma" with sigma = the chunk): slices of consecutive particles padded
// 13% of the Bowl's slots and 21% of the 3 cm box's, the sorted ones 1%. Rows
// shorter than their slice's longest are padded with the particle itself (lanes
// past the last particle: the slice's first lane) at zero weight and gradient, so
// every padded term is +0 or -0 and leaves a sum that started at +0 unchanged.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace ctcr::fluid::detail {

inline constexpr int kLanes = 8;

// One value per lane, as two compiler vectors of four lanes (GCC and Clang vector
// extensions), each an AVX2 register of the x86-64-v3 build. A sweep keeps its lane
// sums in these: as arrays of kLanes, GCC kept them in memory and loaded and stored
// them at every slice row; as one 8-wide vector, wider than the build's registers,
// it still did, through the integer registers (perf: 10% of J^T x on two stores).
// The arithmetic is lane by lane, so the lane width leaves every sum unchanged.
using QuadD = double __attribute__((vector_size(8 * kLanes / 2)));
using QuadF = float __attribute__((vector_size(4 * kLanes / 2)));
struct LaneD {
  QuadD lo, hi;  // lanes [0, kLanes / 2), [kLanes / 2, kLanes)
  double operator[](int r) const { return r < kLanes / 2 ? lo[r] : hi[r - kLanes / 2]; }
  LaneD& operator+=(const LaneD& b) {
    lo += b.lo;
    hi += b.hi;
    return *this;
  }
};
// Lane by lane, and with a scalar on either side (broadcast).
#define CTCR_LANE_OPERATOR(op)                                                                \
  inline LaneD operator op(const LaneD& a, const LaneD& b) { return {a.lo op b.lo, a.hi op b.hi}; } \
  inline LaneD operator op(const LaneD& a, double b) { return {a.lo op b, a.hi op b}; }       \
  inline LaneD operator op(double a, const LaneD& b) { return {a op b.lo, a op b.hi}; }
CTCR_LANE_OPERATOR(+)
CTCR_LANE_OPERATOR(-)
CTCR_LANE_OPERATOR(*)
CTCR_LANE_OPERATOR(/)
#undef CTCR_LANE_OPERATOR

inline LaneD LoadLanes(const double* p) {
  LaneD v;
  std::memcpy(&v.lo, p, sizeof v.lo);
  std::memcpy(&v.hi, p + kLanes / 2, sizeof v.hi);
  return v;
}
inline LaneD LoadLanes(const float* p) {
  QuadF lo, hi;
  std::memcpy(&lo, p, sizeof lo);
  std::memcpy(&hi, p + kLanes / 2, sizeof hi);
  return {__builtin_convertvector(lo, QuadD), __builtin_convertvector(hi, QuadD)};
}
/// base[idx[r]] in lane r.
inline LaneD GatherLanes(const double* base, const int32_t* idx) {
  static_assert(kLanes == 8);
  return {QuadD{base[idx[0]], base[idx[1]], base[idx[2]], base[idx[3]]},
          QuadD{base[idx[4]], base[idx[5]], base[idx[6]], base[idx[7]]}};
}

struct NeighbourSlices {
  std::vector<int64_t> first_slot;  // per slice, then one past the last slot
  std::vector<int32_t> lane;        // per slice, kLanes: the particle in each lane (SortedLanes)
  std::vector<int64_t> slot_of;     // per particle: its first slot (neighbour k: + k kLanes)
  std::vector<int32_t> count;       // per particle: its real neighbours
  std::vector<int32_t> nbr;         // per slot: neighbour index
  std::vector<double> w;            // per slot: W_ij (1/m^3)
  std::vector<float> grad;          // 3 per slot, grad_i W_ij (1/m^4): per slice row x[8] y[8] z[8]

  int64_t width(int64_t s) const { return (first_slot[s + 1] - first_slot[s]) / kLanes; }
  const int32_t* lanes(int64_t s) const { return &lane[kLanes * s]; }
  // Slice row k of slice s: kLanes neighbour indices, weights, 3 x kLanes gradients.
  const int32_t* nbr_row(int64_t s, int64_t k) const { return &nbr[first_slot[s] + kLanes * k]; }
  const double* w_row(int64_t s, int64_t k) const { return &w[first_slot[s] + kLanes * k]; }
  const float* grad_row(int64_t s, int64_t k) const {
    return &grad[3 * (first_slot[s] + kLanes * k)];
  }
};

/// The lanes of the slices of particles [i0, i1): the particles sorted by
/// count[i], longest first, ties in index order (so the same for any thread
/// count); lanes past the last particle repeat their slice's first. lane has
/// room for (i1 - i0) rounded up to kLanes.
/// A counting sort: std::stable_sort was 1.7% of a Bowl sub-step.
inline void SortedLanes(const int32_t* count, int64_t i0, int64_t i1, int32_t* lane) {
  const int64_t m = i1 - i0;
  int32_t most = 0;
  for (int64_t i = i0; i < i1; ++i) most = std::max(most, count[i]);
  std::vector<int64_t> start(size_t(most) + 2, 0);  // rows with more neighbours go first
  for (int64_t i = i0; i < i1; ++i) ++start[most - count[i] + 1];
  for (size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  for (int64_t i = i0; i < i1; ++i) lane[start[most - count[i]]++] = static_cast<int32_t>(i);
  for (int64_t t = m; t % kLanes != 0; ++t) lane[t] = lane[t - t % kLanes];
}

/// Slot order of one slice: lane r (of rows real ones) holds particle lanes[r],
/// whose neighbours are row_nbr[row_off[r], row_off[r] + count[r]).
/// slot[k * kLanes + r] = neighbour k of lane r, or lanes[r] (padding); lanes
/// past rows are all padding. Returns the slice's width.
inline int32_t SlotIndices(const int32_t* row_nbr, const int64_t* row_off, const int32_t* count,
                           int rows, const int32_t* lanes, std::vector<int32_t>& slot) {
  int32_t width = 0;
  for (int r = 0; r < rows; ++r) width = std::max(width, count[r]);
  slot.resize(size_t(kLanes) * width);
  for (int r = 0; r < kLanes; ++r) {
    const int32_t cnt = r < rows ? count[r] : 0;
    const int32_t* row = r < rows ? row_nbr + row_off[r] : nullptr;
    for (int32_t k = 0; k < width; ++k) slot[size_t(kLanes) * k + r] = k < cnt ? row[k] : lanes[r];
  }
  return width;
}

}  // namespace ctcr::fluid::detail
