#include "scenes/scenario.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "scenes/fill.h"
#include "tools/config/config.h"

#ifndef CTCR_SCENES_DATA_DIR
#error "CTCR_SCENES_DATA_DIR must be defined by scenes/CMakeLists.txt"
#endif

namespace ctcr::scenes {

Eigen::Isometry3d PlacementSpec::Pose() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(offset_mm[0], offset_mm[1], offset_mm[2]) * 1e-3;
  X.linear() = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  return X;
}

std::string ScenarioSpec::Check() const {
  if (placements.empty()) return "placements: at least one placement is needed";
  return "";
}

double ScenarioSpec::ParticleSpacing() const {
  return (resolution == "paper" ? paper_spacing_mm : default_spacing_mm) * 1e-3;
}

std::vector<std::string> ScenarioNames() {
  return {"bowl", "two_spheres", "terrain_flat", "terrain_curved"};
}

std::string ScenarioDataDir() { return CTCR_SCENES_DATA_DIR; }

namespace {
// A name ("bowl") is a file of scenes/data/; anything containing '/' or ending in .yaml
// is a path.
std::string ScenarioPath(const std::string& name_or_path) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 &&
                        name_or_path.compare(name_or_path.size() - 5, 5, ".yaml") == 0);
  return is_path ? name_or_path : ScenarioDataDir() + "/" + name_or_path + ".yaml";
}
}  // namespace

ScenarioSpec LoadScenarioSettings(const std::string& name_or_path) {
  const std::string path = ScenarioPath(name_or_path);
  if (!std::filesystem::is_regular_file(path)) {
    std::string known;
    for (const std::string& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("LoadScenario: no scenario file '" + path +
                                "' (shipped scenarios: " + known + ")");
  }
  return config::LoadYamlFile<ScenarioSpec>(path);
}

std::string ScenarioContentHash(const std::string& name_or_path) {
  const std::string path = ScenarioPath(name_or_path);
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path))
    throw std::invalid_argument("ScenarioContentHash: cannot read scenario file '" + path + "'");
  // FNV-1a, 64 bit: no cryptographic claim, a change detector that needs no library.
  constexpr std::uint64_t kOffsetBasis = 14695981039346656037ull;
  constexpr std::uint64_t kPrime = 1099511628211ull;
  std::uint64_t h = kOffsetBasis;
  char buf[4096];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= kPrime;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + hex;
}

ScenarioSpec LoadScenario(const std::string& name_or_path) {
  ScenarioSpec spec = LoadScenarioSettings(name_or_path);
  // The liquid must fit below the top face; this needs the geometry, so it is
  // checked here rather than in Check().
  const Phantom phantom(spec.phantom);
  const double capacity_mL = CavityProfile(phantom).Capacity() * 1e6;
  if (spec.liquid_volume_mL > capacity_mL)
    throw std::invalid_argument(ScenarioPath(name_or_path) + ": liquid_volume_mL: value " +
                                std::to_string(spec.liquid_volume_mL) +
                                " exceeds the phantom's cavity volume " +
                                std::to_string(capacity_mL) + " mL below its top face");
  return spec;
}

}  // namespace ctcr::scenes
