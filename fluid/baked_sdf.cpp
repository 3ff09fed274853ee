#include "fluid/detail/baked_sdf.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace ctcr::fluid::detail {

BakedSdf::BakedSdf(const RigidBoundaryDesc& desc, double spacing, int threads)
    : name(desc.name), lo(desc.aabb_min_B), hi(desc.aabb_max_B) {
  if (!desc.sdf_B) throw std::invalid_argument("boundary '" + desc.name + "': sdf_B is empty");
  if (!((hi - lo).array() > 0.0).all())
    throw std::invalid_argument("boundary '" + desc.name + "': aabb_max_B must exceed aabb_min_B");
  const Eigen::Vector3d ext = hi - lo;
  // Default: half the particle spacing (wall volumes in corners need it), or the
  // spacing where that would exceed 2e7 nodes (~640 MB).
  dx = desc.grid_spacing_m > 0.0 ? desc.grid_spacing_m : 0.5 * spacing;
  if (desc.grid_spacing_m <= 0.0 && ext.prod() / (dx * dx * dx) > 2.0e7) dx = spacing;
  nx = static_cast<int>(std::ceil(ext.x() / dx)) + 1;
  ny = static_cast<int>(std::ceil(ext.y() / dx)) + 1;
  nz = static_cast<int>(std::ceil(ext.z() / dx)) + 1;
  const double nodes = double(nx) * ny * nz;
  if (nodes > 6.0e7)
    throw std::invalid_argument("boundary '" + desc.name + "': grid_spacing_m " +
                                std::to_string(dx) + " gives " + std::to_string(nodes) +
                                " nodes (limit 6e7); raise grid_spacing_m");
  hi = lo + dx * Eigen::Vector3d(nx - 1, ny - 1, nz - 1);
  data.assign(static_cast<size_t>(nodes) * 4, 0.0f);
  const double e = 0.5 * dx;  // central-difference step for the normal
  auto bake_slab = [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const Eigen::Vector3d p = lo + dx * Eigen::Vector3d(i, j, k);
          const auto& f = desc.sdf_B;
          const Eigen::Vector3d g(f(p + Eigen::Vector3d(e, 0, 0)) - f(p - Eigen::Vector3d(e, 0, 0)),
                                  f(p + Eigen::Vector3d(0, e, 0)) - f(p - Eigen::Vector3d(0, e, 0)),
                                  f(p + Eigen::Vector3d(0, 0, e)) - f(p - Eigen::Vector3d(0, 0, e)));
          float* d = &data[4 * Node(i, j, k)];
          d[0] = static_cast<float>(f(p));
          d[1] = static_cast<float>(g.x() / (2 * e));
          d[2] = static_cast<float>(g.y() / (2 * e));
          d[3] = static_cast<float>(g.z() / (2 * e));
        }
  };
  const int t = std::max(1, std::min(threads, nz));
  std::vector<std::thread> pool;
  for (int w = 1; w < t; ++w) pool.emplace_back(bake_slab, nz * w / t, nz * (w + 1) / t);
  bake_slab(0, nz / t);
  for (auto& th : pool) th.join();
}

namespace {
template <class F>
void ParallelSlabs(int nz, int threads, F&& f) {
  const int t = std::max(1, std::min(threads, nz));
  std::vector<std::thread> pool;
  for (int w = 1; w < t; ++w) pool.emplace_back(f, nz * w / t, nz * (w + 1) / t);
  f(0, nz / t);
  for (auto& th : pool) th.join();
}
}  // namespace

void BakedSdf::BakeVolumeDistance(double h, double shift, double scale,
                                  const std::function<double(double)>& kernel_w,
                                  const std::function<double(double)>& psi_flat, int threads) {
  // Quadrature points on a lattice of step h/4 (or the nearest step that divides dx)
  // offset half a step from the nodes, inside the support ball: every node's ball
  // then holds points of one shared lattice, so the solid's indicator is sampled
  // once per lattice point instead of once per node and point (~270 times). The
  // same points integrate the tangent half space, so the quadrature error cancels
  // where the wall is flat.
  const int r = std::max(1, static_cast<int>(std::lround(dx / (0.25 * h))));  // steps per dx
  const double step = dx / r;
  const int m = static_cast<int>(std::ceil(h / step - 1e-9));  // steps to the support
  const int sx = r * (nx - 1) + 2 * m, sy = r * (ny - 1) + 2 * m, sz = r * (nz - 1) + 2 * m;
  std::vector<Eigen::Vector3d> off;
  std::vector<double> wt;
  std::vector<std::ptrdiff_t> lattice_off;  // the point's lattice index less the node's
  for (int i = -m; i < m; ++i)
    for (int j = -m; j < m; ++j)
      for (int k = -m; k < m; ++k) {
        const Eigen::Vector3d o = step * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        const double w = kernel_w(o.norm());
        if (w <= 0.0) continue;
        off.push_back(o);
        wt.push_back(w * step * step * step);
        lattice_off.push_back((std::ptrdiff_t(k) * sy + j) * sx + i);
      }
  // Solid indicator per lattice point, the margin beyond the grid box too (there
  // Distance reads the clamped distance, as everywhere).
  std::vector<char> solid(size_t(sx) * sy * sz);
  ParallelSlabs(sz, threads, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < sy; ++j)
        for (int i = 0; i < sx; ++i) {
          const Eigen::Vector3d p = lo + step * Eigen::Vector3d(i - m + 0.5, j - m + 0.5, k - m + 0.5);
          solid[(size_t(k) * sy + j) * sx + i] = Distance(p, nullptr) < -shift;
        }
  });
  std::vector<float> c(size_t(nx) * ny * nz, 0.0f);
  ParallelSlabs(nz, threads, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const size_t idx = Node(i, j, k);
          const double d = data[4 * idx];
          if (std::abs(d) >= h + 2.0 * dx) continue;
          Eigen::Vector3d n(data[4 * idx + 1], data[4 * idx + 2], data[4 * idx + 3]);
          if (n.norm() < 1e-9) continue;
          n.normalize();
          // The lattice point at the node + (0.5, 0.5, 0.5) step.
          const char* s = &solid[(size_t(r * k + m) * sy + (r * j + m)) * sx + (r * i + m)];
          double acc = 0.0;
          for (size_t q = 0; q < off.size(); ++q) {
            const double in_solid = s[lattice_off[q]] ? 1.0 : 0.0;
            const double half = off[q].dot(n) < -(d + shift) ? 1.0 : 0.0;
            acc += wt[q] * (in_solid - half);
          }
          c[idx] = static_cast<float>(acc);
        }
  });
  // Node volume = flat-wall table at the node distance + quadrature correction
  // (the quadrature error cancels at flat walls); invert the table for d_eff.
  ParallelSlabs(nz, threads, [&](int k0, int k1) {
    for (size_t idx = Node(0, 0, k0); idx < Node(0, 0, k1); ++idx) {
      const double d = data[4 * idx];
      if (c[idx] == 0.0f) {
        c[idx] = static_cast<float>(d);
        continue;
      }
      const double psi = psi_flat(d) + scale * c[idx];  // psi_flat carries the scale too
      double a = -h - shift, b = h + 2.0 * dx;  // psi_flat falls with distance
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (a + b);
        (psi_flat(mid) > psi ? a : b) = mid;
      }
      c[idx] = static_cast<float>(0.5 * (a + b));
    }
  });
  corr.assign(4 * c.size(), 0.0f);
  auto at = [&](int i, int j, int k) {
    i = std::clamp(i, 0, nx - 1); j = std::clamp(j, 0, ny - 1); k = std::clamp(k, 0, nz - 1);
    return double(c[Node(i, j, k)]);
  };
  ParallelSlabs(nz, threads, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          float* o = &corr[4 * Node(i, j, k)];
          o[0] = static_cast<float>(at(i, j, k));
          o[1] = static_cast<float>((at(i + 1, j, k) - at(i - 1, j, k)) / (2 * dx));
          o[2] = static_cast<float>((at(i, j + 1, k) - at(i, j - 1, k)) / (2 * dx));
          o[3] = static_cast<float>((at(i, j, k + 1) - at(i, j, k - 1)) / (2 * dx));
        }
  });
}

Eigen::Vector3d BakedSdf::Cell(const Eigen::Vector3d& c, int* i, int* j, int* k) const {
  const Eigen::Vector3d u = (c - lo) / dx;
  *i = std::clamp(static_cast<int>(u.x()), 0, nx - 2);
  *j = std::clamp(static_cast<int>(u.y()), 0, ny - 2);
  *k = std::clamp(static_cast<int>(u.z()), 0, nz - 2);
  return u;
}

double BakedSdf::VolumeDistance(const Eigen::Vector3d& p_B, Eigen::Vector3d* grad_B) const {
  if (corr.empty()) return Distance(p_B, grad_B);
  const Eigen::Vector3d c = p_B.cwiseMax(lo).cwiseMin(hi);
  int i, j, k;
  const Eigen::Vector3d u = Cell(c, &i, &j, &k);
  const double fx = u.x() - i, fy = u.y() - j, fz = u.z() - k;
  double acc[4] = {0, 0, 0, 0};
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
        const float* d = &corr[4 * Node(i + di, j + dj, k + dk)];
        for (int q = 0; q < 4; ++q) acc[q] += w * d[q];
      }
  const double outside = (p_B - c).norm();
  if (grad_B) *grad_B = outside > 0.0 ? Eigen::Vector3d((p_B - c) / outside)
                                      : Eigen::Vector3d(acc[1], acc[2], acc[3]);
  return acc[0] + outside;
}

void BakedSdf::Prefetch(const Eigen::Vector3d& p_B) const {
  int i, j, k;
  Cell(p_B.cwiseMax(lo).cwiseMin(hi), &i, &j, &k);
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj) {
      const size_t node = Node(i, j + dj, k + dk);  // and node + 1
      __builtin_prefetch(&data[4 * node]);
      __builtin_prefetch(&data[4 * node + 7]);
      if (!corr.empty()) {
        __builtin_prefetch(&corr[4 * node]);
        __builtin_prefetch(&corr[4 * node + 7]);
      }
    }
}

double BakedSdf::Distance(const Eigen::Vector3d& p_B, Eigen::Vector3d* n_B) const {
  const Eigen::Vector3d c = p_B.cwiseMax(lo).cwiseMin(hi);
  const double outside = (p_B - c).norm();
  int i, j, k;
  const Eigen::Vector3d u = Cell(c, &i, &j, &k);
  const double fx = u.x() - i, fy = u.y() - j, fz = u.z() - k;
  double acc[4] = {0, 0, 0, 0};
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
        const float* d = &data[4 * Node(i + di, j + dj, k + dk)];
        for (int q = 0; q < 4; ++q) acc[q] += w * d[q];
      }
  if (n_B) {
    Eigen::Vector3d g(acc[1], acc[2], acc[3]);
    if (outside > 0.0) g = (p_B - c) / outside;  // beyond the box: away from it
    const double gn = g.norm();
    *n_B = gn > 1e-12 ? Eigen::Vector3d(g / gn) : Eigen::Vector3d::UnitZ();
  }
  return acc[0] + outside;
}

}  // namespace ctcr::fluid::detail
