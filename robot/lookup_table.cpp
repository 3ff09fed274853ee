#include "robot/lookup_table.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string_view>

#include "robot/joint_limits.h"
#include "robot/kinematics.h"

namespace ctcr::robot {

const char* ToString(CacheStatus s) {
  switch (s) {
    case CacheStatus::kLoaded: return "loaded";
    case CacheStatus::kBuiltNoCacheFile: return "built (no cache file)";
    case CacheStatus::kRebuiltStale: return "rebuilt (stale cache)";
    case CacheStatus::kRebuiltCorrupt: return "rebuilt (corrupt cache)";
  }
  return "unknown";
}

namespace {

constexpr char kMagic[8] = {'C', 'T', 'C', 'R', 'L', 'U', 'T', '\0'};
constexpr double kMmPerM = 1e3;
constexpr int kCellBias = 1 << 20;  // cell indices packed as 21-bit unsigned fields

std::uint64_t Fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t columns;
  std::uint64_t key;
  std::uint64_t rows;
  std::uint64_t dropped;
};

bool Better(double c, int k, double best_c, int best_k) {
  return c < best_c || (c == best_c && k < best_k);
}

}  // namespace

std::uint64_t LookupTable::Key(const CtcrModel& model, const LookupTableConfig& cfg) {
  std::uint64_t h = model.ParamHash();
  const std::uint64_t parts[3] = {static_cast<std::uint64_t>(cfg.num_samples), cfg.seed, kFormatVersion};
  // Another build (compiler, instruction set) computes other last bits: its file is not ours.
  const std::string_view build = CTCR_BUILD_ID;
  return Fnv1a(build.data(), build.size(), Fnv1a(parts, sizeof parts, h));
}

LookupTable LookupTable::Build(const CtcrModel& model, const LookupTableConfig& cfg) {
  LookupTable t;
  t.model_ = model;
  t.cfg_ = cfg;
  t.key_ = Key(model, cfg);
  JointSampler sampler(model);
  std::mt19937_64 rng(cfg.seed);
  t.samples_.resize(cfg.num_samples, 9);
  int n = 0;
  for (int k = 0; k < cfg.num_samples; ++k) {
    const Joints q = sampler.Sample(rng);
    // Cold solves: each sample is independent of the previous one.
    const FkResult fk = SolveFk(model, q, nullptr, FkOutput::kTipOnly);
    if (!fk.converged) {
      ++t.dropped_;
      continue;
    }
    t.samples_.row(n).head<6>() = q.transpose();
    t.samples_.row(n).tail<3>() = fk.X_B_tip.translation().transpose();
    ++n;
  }
  t.samples_.conservativeResize(n, 9);
  t.BuildIndex();
  return t;
}

void LookupTable::Save(const std::string& path) const {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kFormatVersion;
  h.columns = 9;
  h.key = key_;
  h.rows = static_cast<std::uint64_t>(samples_.rows());
  h.dropped = static_cast<std::uint64_t>(dropped_);
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(samples_.size());
  const std::uint64_t sum = Fnv1a(samples_.data(), bytes, Fnv1a(&h, sizeof h));
  // Write beside and rename, so a crash never leaves a half file under the real name. The
  // temporary name is the writer's own: trials run in parallel build the same table, and a
  // shared name let one writer rename the other's file away before it could. The host is
  // in it too: cluster nodes may share the cache folder.
  static std::atomic<unsigned long> counter{0};
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  const std::string tmp = path + ".tmp." + host + "." + std::to_string(::getpid()) + "." +
                          std::to_string(counter++);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("lookup table: cannot write " + tmp);
    f.write(reinterpret_cast<const char*>(&h), sizeof h);
    f.write(reinterpret_cast<const char*>(samples_.data()), static_cast<std::streamsize>(bytes));
    f.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    if (!f) throw std::runtime_error("lookup table: write failed for " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("lookup table: cannot rename " + tmp + " to " + path);
  }
}

LookupTable LookupTable::LoadOrBuild(const CtcrModel& model, const LookupTableConfig& cfg,
                                     const std::string& cache_path, CacheStatus* status) {
  CacheStatus st = CacheStatus::kBuiltNoCacheFile;
  std::ifstream f(cache_path, std::ios::binary);
  if (f) {
    st = CacheStatus::kRebuiltCorrupt;
    Header h{};
    f.seekg(0, std::ios::end);
    const auto file_size = static_cast<std::uint64_t>(f.tellg());
    f.seekg(0);
    if (file_size >= sizeof h && f.read(reinterpret_cast<char*>(&h), sizeof h) &&
        std::memcmp(h.magic, kMagic, sizeof kMagic) == 0 && h.columns == 9) {
      if (h.version != kFormatVersion || h.key != Key(model, cfg)) {
        st = CacheStatus::kRebuiltStale;
      } else if (h.rows <= static_cast<std::uint64_t>(cfg.num_samples) &&
                 file_size == sizeof h + h.rows * 9 * sizeof(double) + sizeof(std::uint64_t)) {
        LookupTable t;
        t.model_ = model;
        t.cfg_ = cfg;
        t.key_ = h.key;
        t.dropped_ = static_cast<int>(h.dropped);
        t.samples_.resize(static_cast<Eigen::Index>(h.rows), 9);
        const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(t.samples_.size());
        std::uint64_t sum = 0;
        if (f.read(reinterpret_cast<char*>(t.samples_.data()), static_cast<std::streamsize>(bytes)) &&
            f.read(reinterpret_cast<char*>(&sum), sizeof sum) &&
            sum == Fnv1a(t.samples_.data(), bytes, Fnv1a(&h, sizeof h)) && t.samples_.allFinite()) {
          t.BuildIndex();
          if (status) *status = CacheStatus::kLoaded;
          return t;
        }
      }
    }
  }
  f.close();
  LookupTable t = Build(model, cfg);
  t.Save(cache_path);
  if (status) *status = st;
  return t;
}

std::array<int, 3> LookupTable::Cell(const Eigen::Vector3d& p_B) const {
  std::array<int, 3> c;
  for (int a = 0; a < 3; ++a) {
    const double v = std::floor(p_B[a] * kMmPerM / cfg_.cell_mm);
    c[a] = static_cast<int>(std::clamp(v, -kCellBias + 1.0, kCellBias - 2.0));
  }
  return c;
}

std::uint64_t LookupTable::CellKey(int ix, int iy, int iz) {
  return (static_cast<std::uint64_t>(ix + kCellBias) << 42) |
         (static_cast<std::uint64_t>(iy + kCellBias) << 21) | static_cast<std::uint64_t>(iz + kCellBias);
}

void LookupTable::BuildIndex() {
  const int n = static_cast<int>(samples_.rows());
  std::vector<std::uint64_t> keys(n);
  cell_min_ = {std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::max()};
  cell_max_ = {std::numeric_limits<int>::min(), std::numeric_limits<int>::min(), std::numeric_limits<int>::min()};
  for (int k = 0; k < n; ++k) {
    const auto c = Cell(samples_.row(k).tail<3>().transpose());
    keys[k] = CellKey(c[0], c[1], c[2]);
    for (int a = 0; a < 3; ++a) {
      cell_min_[a] = std::min(cell_min_[a], c[a]);
      cell_max_[a] = std::max(cell_max_[a], c[a]);
    }
  }
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  cells_.clear();
  cells_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n;) {
    int j = i;
    while (j < n && keys[order_[j]] == keys[order_[i]]) ++j;
    cells_.emplace(keys[order_[i]], std::make_pair(i, j));
    i = j;
  }
}

double LookupTable::Cost(int k, const Eigen::Vector3d& p_B_target, const Joints& q_current) const {
  const auto row = samples_.row(k);
  const double task_mm = (row.tail<3>().transpose() - p_B_target).norm() * kMmPerM;
  // Whole turns cost nothing: the distance is to the sample's nearest copy.
  const Joints q_k = NearestEquivalentRotations(model_, row.head<6>().transpose(), q_current);
  double joint2 = 0.0;
  for (int j = 0; j < 6; ++j) {
    const double d = (q_k[j] - q_current[j]) * (j < 3 ? 1.0 : kMmPerM);  // rad, mm
    joint2 += cfg_.joint_distance_scale[j] * d * d;
  }
  return task_mm + cfg_.joint_distance_weight * std::sqrt(joint2);
}

namespace {
/// The hit for sample best_k (none when best_k < 0).
TableHit MakeHit(const CtcrModel& model,
                 const Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>& samples,
                 int best_k, double best_c, const Eigen::Vector3d& p_B_target,
                 const Joints& q_current) {
  TableHit hit;
  if (best_k < 0) return hit;
  hit.found = true;
  hit.index = best_k;
  hit.q = NearestEquivalentRotations(model, samples.row(best_k).head<6>().transpose(), q_current);
  hit.p_B_tip = samples.row(best_k).tail<3>().transpose();
  hit.task_distance_m = (hit.p_B_tip - p_B_target).norm();
  hit.cost = best_c;
  return hit;
}
}  // namespace

TableHit LookupTable::Query(const Eigen::Vector3d& p_B_target, const Joints& q_current,
                            int window_cells, const std::vector<int>& exclude) const {
  const int w = window_cells < 0 ? cfg_.window_cells : window_cells;
  const auto c = Cell(p_B_target);
  double best_c = std::numeric_limits<double>::infinity();
  int best_k = -1;
  // Only the part of the window that overlaps occupied cells is visited.
  const int x0 = std::max(c[0] - w, cell_min_[0]), x1 = std::min(c[0] + w, cell_max_[0]);
  const int y0 = std::max(c[1] - w, cell_min_[1]), y1 = std::min(c[1] + w, cell_max_[1]);
  const int z0 = std::max(c[2] - w, cell_min_[2]), z1 = std::min(c[2] + w, cell_max_[2]);
  for (int ix = x0; ix <= x1; ++ix)
    for (int iy = y0; iy <= y1; ++iy)
      for (int iz = z0; iz <= z1; ++iz) {
        const auto it = cells_.find(CellKey(ix, iy, iz));
        if (it == cells_.end()) continue;
        for (int i = it->second.first; i < it->second.second; ++i) {
          const int k = order_[i];
          if (!exclude.empty() && std::binary_search(exclude.begin(), exclude.end(), k)) continue;
          const double cost = Cost(k, p_B_target, q_current);
          if (Better(cost, k, best_c, best_k)) {
            best_c = cost;
            best_k = k;
          }
        }
      }
  return MakeHit(model_, samples_, best_k, best_c, p_B_target, q_current);
}

TableHit LookupTable::QueryBruteForce(const Eigen::Vector3d& p_B_target, const Joints& q_current,
                                      int window_cells) const {
  const auto c = Cell(p_B_target);
  double best_c = std::numeric_limits<double>::infinity();
  int best_k = -1;
  for (int k = 0; k < static_cast<int>(samples_.rows()); ++k) {
    if (window_cells >= 0) {
      const auto ck = Cell(samples_.row(k).tail<3>().transpose());
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside = inside && std::abs(ck[a] - c[a]) <= window_cells;
      if (!inside) continue;
    }
    const double cost = Cost(k, p_B_target, q_current);
    if (Better(cost, k, best_c, best_k)) {
      best_c = cost;
      best_k = k;
    }
  }
  return MakeHit(model_, samples_, best_k, best_c, p_B_target, q_current);
}

TableHit LookupTable::QueryWidening(const Eigen::Vector3d& p_B_target, const Joints& q_current) const {
  for (int w = std::max(cfg_.window_cells, 1); w <= 4 * std::max(cfg_.window_cells, 1); w *= 2) {
    const TableHit hit = Query(p_B_target, q_current, w);
    if (hit.found) return hit;
  }
  // Far outside the sampled workspace: a linear scan costs less than huge windows.
  return QueryBruteForce(p_B_target, q_current, -1);
}

}  // namespace ctcr::robot
