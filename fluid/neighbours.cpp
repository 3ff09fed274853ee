// Neighbour search: particles sorted by grid cell (cells of the support radius h, keys
// relative to the particles' bounding box), then each particle's neighbours within h,
// stored in slices of kLanes particles (neighbour_slices.h) with their kernel weights and
// gradients, built once per sub-step and read by every later pass of it.

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fluid/detail/solver.h"
#include "fluid/detail/nearly_sorted.h"
#include "fluid/detail/neighbour_runs.h"

namespace ctcr::fluid::detail {

namespace {

constexpr uint64_t kCellMask = (1u << 21) - 1;  // 21 bits per axis of a cell key

// Cubic spline W and (dW/dr)/r times the offset, for m neighbour offsets. Its own
// function with restrict arguments: inlined into the neighbour build, GCC took the
// buffers as possibly aliased and left the loop scalar; here it is vectorised.
struct PairKernelConstants {
  double inv_h, kw, l_h, l_h2;
};
// m: a multiple of kLanes / 2 (the slots of whole slices). Written in lane vectors:
// as a scalar loop GCC did not vectorise it (it may not run the piece the branch on q
// skips, since an operation there could trap) and the branch was unpredictable. Each
// lane forms the scalar loop's operations, so the values are the same.
void PairKernels(int64_t m, const double* __restrict cdx, const double* __restrict cdy,
                 const double* __restrict cdz, const PairKernelConstants& c,
                 double* __restrict out_w, double* __restrict out_gx,
                 double* __restrict out_gy, double* __restrict out_gz) {
  constexpr int kQuad = kLanes / 2;
  const double inv_h = c.inv_h, kw = c.kw, l_h = c.l_h, l_h2 = c.l_h2;
  const QuadD one = QuadD{} + 1.0;
  auto load = [](const double* p) {
    QuadD v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  auto store = [](double* p, const QuadD& v) { std::memcpy(p, &v, sizeof v); };
  for (int64_t t = 0; t < m; t += kQuad) {
    const QuadD dx = load(cdx + t), dy = load(cdy + t), dz = load(cdz + t);
    const QuadD r2 = dx * dx + dy * dy + dz * dz;
    QuadD rr;
    for (int l = 0; l < kQuad; ++l) rr[l] = std::sqrt(r2[l]);
    const QuadD q = rr * inv_h;
    const QuadD a = 1.0 - q;
    const auto inner = q <= 0.5;
    // Cubic spline: dW/dr / r and W, inner (q <= 1/2) and outer pieces.
    const QuadD f = inner ? l_h2 * (3.0 * q - 2.0) : -l_h * a * a / (rr > 0.0 ? rr : one);
    store(out_w + t, inner ? kw * (6.0 * q * q * (q - 1.0) + 1.0) : 2.0 * kw * a * a * a);
    store(out_gx + t, f * dx);
    store(out_gy + t, f * dy);
    store(out_gz + t, f * dz);
  }
}

// The first position p >= from with keys[p] >= key (keys ascending; keys.size() if
// none). From one cell to the next, a bound of the neighbour runs moves a cell or
// two, so a short forward scan finds it; binary searches from scratch, with their
// unpredictable branches, were a fifth of the neighbour search.
int64_t AdvanceToKey(const std::vector<uint64_t>& keys, int64_t from, uint64_t key) {
  const int64_t size = static_cast<int64_t>(keys.size());
  for (int step = 0; step < 4; ++step, ++from)
    if (from == size || keys[from] >= key) return from;
  return std::lower_bound(keys.begin() + from, keys.end(), key) - keys.begin();
}

}  // namespace

void Solver::SortAndNeighbours() {
  Workspace& w = *w_;
  if (N() == 0) {
    w.nb.first_slot.assign(1, 0);
    w.nb.count.clear();
    return;
  }
  SortByCell();
  NeighbourRows();
  NeighbourSlots();
}

void Solver::SortByCell() {
  Workspace& w = *w_;
  const int64_t n = N();
  const int64_t chunks = Chunks();
  w.partial.resize(3 * chunks);
  For([&](int64_t i0, int64_t i1, int64_t c) {
    double lx = s_.x[i0], ly = s_.y[i0], lz = s_.z[i0];
    for (int64_t i = i0 + 1; i < i1; ++i) {
      lx = std::min(lx, s_.x[i]); ly = std::min(ly, s_.y[i]); lz = std::min(lz, s_.z[i]);
    }
    w.partial[3 * c] = lx; w.partial[3 * c + 1] = ly; w.partial[3 * c + 2] = lz;
  });
  Eigen::Vector3d lo(w.partial[0], w.partial[1], w.partial[2]);
  for (int64_t c = 1; c < chunks; ++c)
    lo = lo.cwiseMin(Eigen::Vector3d(w.partial[3 * c], w.partial[3 * c + 1], w.partial[3 * c + 2]));
  const double inv = 1.0 / h_;
  auto cell = [&](double v, double l) {
    const double c = std::floor((v - l) * inv);
    return static_cast<uint64_t>(std::clamp(c, 0.0, double(kCellMask - 1)) + 1.0);  // keep 0 free
  };
  w.keyed.resize(n);
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      const uint64_t key = (cell(s_.x[i], lo.x()) << 42) | (cell(s_.y[i], lo.y()) << 21) |
                           cell(s_.z[i], lo.z());
      w.keyed[i] = {key, i};
    }
  });
  // Nearly sorted from the last sub-step; the (key, index) pairs are unique, so
  // any sort gives the same order.
  if (!std::is_sorted(w.keyed.begin(), w.keyed.end())) {
    NearlySortedSort(w.keyed);
    auto permute = [&](std::vector<double>& a) {
      w.tmp.resize(n);
      For([&](int64_t i0, int64_t i1, int64_t) {
        for (int64_t i = i0; i < i1; ++i) w.tmp[i] = a[w.keyed[i].second];
      });
      a.swap(w.tmp);
    };
    permute(s_.x); permute(s_.y); permute(s_.z);
    permute(s_.vx); permute(s_.vy); permute(s_.vz);
    permute(s_.pressure_pa);
    if (!s_.mass_fraction.empty()) permute(s_.mass_fraction);
    if (int64_t(w.body_lb.size()) == n) permute(w.body_lb);
  }
  w.cell_key.clear();
  w.cell_start.clear();
  for (int64_t i = 0; i < n; ++i)
    if (i == 0 || w.keyed[i].first != w.keyed[i - 1].first) {
      w.cell_key.push_back(w.keyed[i].first);
      w.cell_start.push_back(i);
    }
  w.cell_start.push_back(n);
}

void Solver::NeighbourRows() {
  Workspace& w = *w_;
  const int64_t n = N();
  const int64_t chunks = Chunks();
  w.chunk_cand.resize(chunks);
  w.chunk_pair.resize(chunks);
  w.chunk_slot.resize(chunks);
  w.chunk_off.resize(chunks);
  w.nb.count.resize(n);
  w.nb.first_slot.resize((n + kLanes - 1) / kLanes + 1);
  w.nb.lane.resize(size_t(kLanes) * ((n + kLanes - 1) / kLanes));
  w.nb.slot_of.resize(n);
  const double h2 = h_ * h_;
  static_assert(kChunk % kLanes == 0, "chunks hold whole slices");
  For([&](int64_t i0, int64_t i1, int64_t c) {
    // Pass 1: each row's neighbours (in cand, at off), the lanes, and each slice's
    // slot count.
    auto& cand = w.chunk_cand[c];
    uint64_t last_key = ~0ull;
    int64_t ranges[9][2];
    int64_t bound[9][2] = {};  // positions in cell_key of each run's first and end cell
    auto& off = w.chunk_off[c];
    off.resize(i1 - i0 + 1);
    // Each row: the exact test over the 9 cell runs (contiguous: vectorised), then a
    // branch-free compaction of the neighbours' indices, rows one after the other.
    int64_t m = 0;
    for (int64_t i = i0; i < i1; ++i) {
      const uint64_t key = w.keyed[i].first;
      if (key != last_key) {
        last_key = key;
        const uint64_t cx = key >> 42, cy = (key >> 21) & kCellMask, cz = key & kCellMask;
        int r = 0;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy, ++r) {
            const uint64_t base = ((cx + dx) << 42) | ((cy + dy) << 21);
            // Keys rise along the chunk, so each bound only moves forward.
            bound[r][0] = AdvanceToKey(w.cell_key, bound[r][0], base | (cz - 1));
            bound[r][1] = AdvanceToKey(w.cell_key, std::max(bound[r][0], bound[r][1]),
                                       (base | (cz + 1)) + 1);
            ranges[r][0] = w.cell_start[bound[r][0]];
            ranges[r][1] = w.cell_start[bound[r][1]];
          }
      }
      const double xi = s_.x[i], yi = s_.y[i], zi = s_.z[i];
      off[i - i0] = m;
      for (int r = 0; r < 9; ++r) {
        const int64_t j0 = ranges[r][0], len = ranges[r][1] - j0;
        if (int64_t(cand.size()) < m + len + 8) cand.resize(2 * (m + len + 8));
        m += RunNeighbours(len, xi, yi, zi, &s_.x[j0], &s_.y[j0], &s_.z[j0], h2,
                           static_cast<int32_t>(j0), i - j0, cand.data() + m);
      }
      w.nb.count[i] = static_cast<int32_t>(m - off[i - i0]);
    }
    off[i1 - i0] = m;
    // The lanes, longest rows first; a slice's first lane is its longest.
    SortedLanes(w.nb.count.data(), i0, i1, &w.nb.lane[i0]);
    ForSlices(i0, i1, [&](int64_t sl, int) {
      w.nb.first_slot[sl] = int64_t(kLanes) * w.nb.count[w.nb.lanes(sl)[0]];  // its slot count, for now
    });
  });
}

void Solver::NeighbourSlots() {
  Workspace& w = *w_;
  const int64_t n = N();
  // Slot counts -> first slots.
  const int64_t slices = (n + kLanes - 1) / kLanes;
  int64_t total = 0;
  for (int64_t sl = 0; sl < slices; ++sl) {
    const int64_t slots = w.nb.first_slot[sl];
    w.nb.first_slot[sl] = total;
    total += slots;
  }
  w.nb.first_slot[slices] = total;
  w.nb.nbr.resize(total);
  w.nb.grad.resize(3 * total);
  w.nb.w.resize(total);
  const PairKernelConstants kern{1.0 / h_, k_.k, k_.l / h_, k_.l / (h_ * h_)};
  // Pass 2: slot order, then weight and gradient of every slot, straight into
  // place. A padding slot's offset is zero, so its gradient is too (+-0); its
  // weight (W(0)) is zeroed.
  For([&](int64_t i0, int64_t i1, int64_t c) {
    const std::vector<int32_t>& cand = w.chunk_cand[c];
    auto& pair_buf = w.chunk_pair[c];
    auto& slot = w.chunk_slot[c];
    const std::vector<int64_t>& off = w.chunk_off[c];
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      const int32_t* lanes = w.nb.lanes(sl);
      int32_t count[kLanes] = {};
      int64_t row_off[kLanes] = {};
      for (int r = 0; r < rows; ++r) {
        count[r] = w.nb.count[lanes[r]];
        row_off[r] = off[lanes[r] - i0];
        w.nb.slot_of[lanes[r]] = w.nb.first_slot[sl] + r;
      }
      const int32_t width = SlotIndices(cand.data(), row_off, count, rows, lanes, slot);
      // A slice whose particles have no neighbours has no slots: nothing to write, and
      // its first slot may be one past the end of empty lists (UBSan: a null memcpy).
      if (width == 0) return;
      const int64_t S = int64_t(kLanes) * width;
      if (int64_t(pair_buf.size()) < 7 * S) pair_buf.resize(7 * S);
      double* __restrict out_w = pair_buf.data();
      double* __restrict out_gx = out_w + S;
      double* __restrict out_gy = out_gx + S;
      double* __restrict out_gz = out_gy + S;
      double* __restrict cdx = out_gz + S;
      double* __restrict cdy = cdx + S;
      double* __restrict cdz = cdy + S;
      const int32_t* __restrict sj = slot.data();
      double xl[kLanes], yl[kLanes], zl[kLanes];
      for (int r = 0; r < kLanes; ++r) {
        const int64_t i = lanes[r];
        xl[r] = s_.x[i]; yl[r] = s_.y[i]; zl[r] = s_.z[i];
      }
      const double* __restrict px = s_.x.data();
      const double* __restrict py = s_.y.data();
      const double* __restrict pz = s_.z.data();
      for (int64_t k = 0; k < width; ++k)  // gather
#pragma omp simd
        for (int r = 0; r < kLanes; ++r) {
          const int64_t t = k * kLanes + r, j = sj[t];
          cdx[t] = xl[r] - px[j];
          cdy[t] = yl[r] - py[j];
          cdz[t] = zl[r] - pz[j];
        }
      PairKernels(S, cdx, cdy, cdz, kern, out_w, out_gx, out_gy, out_gz);
      if (!s_.mass_fraction.empty()) {  // a leaving neighbour j weighs m_j = m f_j
        const double* __restrict f = s_.mass_fraction.data();
        for (int64_t t = 0; t < S; ++t) {
          const double fj = f[sj[t]];
          out_w[t] *= fj; out_gx[t] *= fj; out_gy[t] *= fj; out_gz[t] *= fj;
        }
      }
      // Indices, weights, float gradients x[8] y[8] z[8] per slice row.
      const int64_t base = w.nb.first_slot[sl];
      std::memcpy(&w.nb.nbr[base], sj, S * sizeof(int32_t));
      double* __restrict o_w = &w.nb.w[base];
      float* __restrict o_g = &w.nb.grad[3 * base];
      for (int64_t k = 0; k < width; ++k) {
#pragma omp simd
        for (int r = 0; r < kLanes; ++r)
          o_w[k * kLanes + r] = k < count[r] ? out_w[k * kLanes + r] : 0.0;
#pragma omp simd
        for (int r = 0; r < kLanes; ++r) {
          o_g[3 * kLanes * k + r] = static_cast<float>(out_gx[k * kLanes + r]);
          o_g[3 * kLanes * k + kLanes + r] = static_cast<float>(out_gy[k * kLanes + r]);
          o_g[3 * kLanes * k + 2 * kLanes + r] = static_cast<float>(out_gz[k * kLanes + r]);
        }
      }
    });
  });
}

}  // namespace ctcr::fluid::detail
