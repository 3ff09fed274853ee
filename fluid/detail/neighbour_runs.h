#pragma once
// The neighbour search's inner step (internal to neighbours.cpp; included by its test
// only): the particles of one contiguous index run of the cell grid that lie
// within the support radius of a particle, as indices in run order.

#include <cstdint>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "fluid/detail/neighbour_slices.h"

namespace ctcr::fluid::detail {

/// The particles of a contiguous run [j0, j0 + len) nearer than sqrt(h2) to
/// (xi, yi, zi), but the one at run position skip: their indices in order, into
/// out (room for len + 8). Returns how many. 8 candidates at a time, as the AVX2 form.
inline int64_t RunNeighboursPortable(int64_t len, double xi, double yi, double zi,
                                     const double* __restrict x, const double* __restrict y,
                                     const double* __restrict z, double h2, int32_t j0,
                                     int64_t skip, int32_t* __restrict out) {
  int64_t m = 0;
  for (int64_t t0 = 0; t0 < len; t0 += 8) {
    const int64_t n = len - t0 < 8 ? len - t0 : 8;
    double r2[8];
    for (int64_t t = 0; t < n; ++t) {  // vectorised
      const double dx = xi - x[t0 + t], dy = yi - y[t0 + t], dz = zi - z[t0 + t];
      r2[t] = dx * dx + dy * dy + dz * dz;
    }
    if (skip >= t0 && skip < t0 + n) r2[skip - t0] = h2;  // not its own neighbour
    for (int64_t t = 0; t < n; ++t) {  // branch-free: store always, advance when it is one
      out[m] = j0 + static_cast<int32_t>(t0 + t);
      m += r2[t] < h2;
    }
  }
  return m;
}

#if defined(__AVX2__)
// The positions of the set bits of each 8-bit mask, in order (then zeros): the
// permutation that packs the accepted candidates of 8 to the front.
struct CompactionTable {
  alignas(32) int32_t first[256][8];
};
inline constexpr CompactionTable MakeCompactionTable() {
  CompactionTable t{};
  for (int k = 0; k < 256; ++k)
    for (int b = 0, m = 0; b < 8; ++b)
      if (k >> b & 1) t.first[k][m++] = b;
  return t;
}
inline constexpr CompactionTable kCompaction = MakeCompactionTable();

// The same with AVX2 (the x86-64-v3 build), 8 candidates at a time, the last ones
// masked: distances, test, and a compaction by a permutation looked up from the
// mask, one store. Runs hold ~24 particles, so a scalar tail cost as much as the
// vector part. The distances are the portable form's operations, and the
// permutation keeps the order, so the lists, and every result, are the same. (On
// the AVX-512 host this lookup was as fast as AVX-512's compress, 2026-12-15.)
inline int64_t RunNeighboursAvx2(int64_t len, double xi, double yi, double zi,
                                 const double* __restrict x, const double* __restrict y,
                                 const double* __restrict z, double h2, int32_t j0,
                                 int64_t skip, int32_t* __restrict out) {
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256d h2v = _mm256_set1_pd(h2);
  auto half = [&](int64_t t) {  // the mask of the 4 candidates from t
    const __m256i valid = _mm256_cmpgt_epi64(_mm256_set1_epi64x(len - t), lane);
    const QuadD dx = xi - QuadD(_mm256_maskload_pd(x + t, valid));
    const QuadD dy = yi - QuadD(_mm256_maskload_pd(y + t, valid));
    const QuadD dz = zi - QuadD(_mm256_maskload_pd(z + t, valid));
    const QuadD d2 = dx * dx + dy * dy + dz * dz;  // as the portable form
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(__m256d(d2), h2v, _CMP_LT_OQ),
                                     _mm256_castsi256_pd(valid));
    return unsigned(_mm256_movemask_pd(in));
  };
  int64_t m = 0;
  for (int64_t t = 0; t < len; t += 8) {
    unsigned k = half(t) | half(t + 4) << 4;
    if (skip >= t && skip < t + 8) k &= ~(1u << (skip - t));  // not its own
    const __m256i perm =
        _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompaction.first[k]));
    const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(j0 + int32_t(t)), perm);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), idx);
    m += __builtin_popcount(k);
  }
  return m;
}
#endif

/// RunNeighboursPortable's result, by the fastest form this build has.
inline int64_t RunNeighbours(int64_t len, double xi, double yi, double zi,
                             const double* __restrict x, const double* __restrict y,
                             const double* __restrict z, double h2, int32_t j0, int64_t skip,
                             int32_t* __restrict out) {
#if defined(__AVX2__)
  return RunNeighboursAvx2(len, xi, yi, zi, x, y, z, h2, j0, skip, out);
#else
  return RunNeighboursPortable(len, xi, yi, zi, x, y, z, h2, j0, skip, out);
#endif
}

}  // namespace ctcr::fluid::detail
