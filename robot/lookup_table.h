#pragma once
// The paper's lookup table: N sampled joint vectors with their tip positions
// (N x 9), bucketed in a cubic grid (1 mm cells by default), searched in a
// window of cells around a target. Cached on disk in a versioned binary file
// keyed by a hash of the model and table parameters; a stale or corrupt file
// is rebuilt, never trusted.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "robot/ctcr_model.h"

namespace ctcr::robot {

struct LookupTableConfig {
  int num_samples = 100000;
  std::uint64_t seed = 1;              // JointSampler seed
  double cell_mm = 1.0;                // grid cell edge, mm
  int window_cells = 2;                // query window half-width in cells (w)
  // Cost = |p - target| [mm] + joint_distance_weight * sqrt(sum w_j dq_j^2),
  // dq in rad and mm.
  double joint_distance_weight = 0.05;
  std::array<double, 6> joint_distance_scale{1.0, 1.0, 0.1, 1.0, 1.0, 1.0};

  template <class A>
  void Serialize(A& a) {
    a("num_samples", num_samples, 1, 100000000, "Number of sampled configurations N");
    a("seed", seed, 0.0, 1.8e19, "Seed of the sampling RNG");
    a("cell_mm", cell_mm, 1e-3, 1000.0, "Grid cell edge in mm");
    a("window_cells", window_cells, 0, 1000, "Query window half-width w in cells");
    a("joint_distance_weight", joint_distance_weight, 0.0, 1e6,
      "Weight of the joint-space distance to the current joints, mm per unit");
    a("joint_distance_scale", joint_distance_scale, 0.0, 1e6,
      "Per-joint weights inside the joint distance (rad^-2 x3, mm^-2 x3)");
  }
};

struct TableHit {
  bool found = false;
  int index = -1;
  Joints q = Joints::Zero();
  Eigen::Vector3d p_B_tip = Eigen::Vector3d::Zero();  // m
  double task_distance_m = 0.0;
  double cost = 0.0;  // the minimised cost (mm)
};

enum class CacheStatus { kLoaded, kBuiltNoCacheFile, kRebuiltStale, kRebuiltCorrupt };
const char* ToString(CacheStatus s);

class LookupTable {
 public:
  static constexpr std::uint32_t kFormatVersion = 1;

  /// Samples cfg.num_samples valid joints (seeded) and solves FK for each;
  /// samples whose FK did not converge are dropped (counted in dropped()).
  static LookupTable Build(const CtcrModel& model, const LookupTableConfig& cfg);
  /// Loads `cache_path` if its header, key, size and checksum all match;
  /// otherwise builds and (re)writes it. `status` (nullable) says which.
  static LookupTable LoadOrBuild(const CtcrModel& model, const LookupTableConfig& cfg,
                                 const std::string& cache_path, CacheStatus* status = nullptr);
  /// @throws std::runtime_error if the file cannot be written.
  void Save(const std::string& path) const;

  /// Best sample among the cells within `window_cells` (-1: config) of the
  /// target's cell. found=false when those cells are empty. The joint
  /// distance, and the returned q, use the copy of the sample whose rotations
  /// are whole turns nearest q_current (same tip, no needless full turns).
  /// `exclude` (sorted sample indices) are skipped: IK uses it to try a
  /// different sample after one led nowhere.
  TableHit Query(const Eigen::Vector3d& p_B_target, const Joints& q_current,
                 int window_cells = -1, const std::vector<int>& exclude = {}) const;
  /// Reference for tests: the same cost over every sample, restricted to the
  /// same window of cells (window_cells < 0: no restriction).
  TableHit QueryBruteForce(const Eigen::Vector3d& p_B_target, const Joints& q_current,
                           int window_cells) const;
  /// Widens the window until some cell holds a sample (for unreachable targets).
  TableHit QueryWidening(const Eigen::Vector3d& p_B_target, const Joints& q_current) const;

  std::size_t size() const { return static_cast<std::size_t>(samples_.rows()); }
  int dropped() const { return dropped_; }
  /// Row k: q (6, SI) then p_B_tip (3, m).
  const Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>& samples() const { return samples_; }
  std::uint64_t key() const { return key_; }
  const LookupTableConfig& config() const { return cfg_; }

  /// Cache key: model.ParamHash() combined with the sampling parameters and the build
  /// (compiler, instruction set), which decides the samples' last bits.
  static std::uint64_t Key(const CtcrModel& model, const LookupTableConfig& cfg);

 private:
  void BuildIndex();
  double Cost(int k, const Eigen::Vector3d& p_B_target, const Joints& q_current) const;
  std::array<int, 3> Cell(const Eigen::Vector3d& p_B) const;
  static std::uint64_t CellKey(int ix, int iy, int iz);

  CtcrModel model_;  // its alpha range turns samples into their nearest copies
  LookupTableConfig cfg_;
  std::uint64_t key_ = 0;
  int dropped_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> samples_;
  // Samples sorted by cell; cell key -> [begin, end) into order_.
  std::vector<int> order_;
  std::unordered_map<std::uint64_t, std::pair<int, int>> cells_;
  std::array<int, 3> cell_min_{0, 0, 0}, cell_max_{0, 0, 0};
};

}  // namespace ctcr::robot
