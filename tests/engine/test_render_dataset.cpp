// Dataset export: layout, manifest content, round trip through the reader.
#include "engine/render/dataset_writer.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace ctcr::engine::render {
namespace {
namespace fs = std::filesystem;

constexpr double kDepthQuantum_m = 1e-4;  // 0.1 mm PNG units: round-trip error <= half of it

RenderOutput SyntheticFrame(int w, int h, int seed) {
  RenderOutput f;
  f.width = w;
  f.height = h;
  for (int i = 0; i < w * h; ++i) {
    f.rgb.insert(f.rgb.end(), {std::uint8_t(i * 7 + seed), std::uint8_t(i * 3), std::uint8_t(255 - i)});
    f.depth_m.push_back(i % 5 == 0 ? 0.0f : 0.1f + 0.0123f * (i % 17) + seed * 1e-3f);
    f.labels.push_back(static_cast<std::uint8_t>(i % kLabelCount));
  }
  f.depth_m[1] = 7.0f;  // beyond 6.5535 m: stored as invalid
  return f;
}

TEST(DatasetWriter, WritesTheLayoutAndReadsItBack) {
  const fs::path dir = fs::temp_directory_path() / "ctcr_test_render_dataset";
  fs::remove_all(dir);
  DatasetWriter writer(dir.string());
  DatasetFrameInfo info;
  info.intrinsics = {8, 6, 500.5, 501.5, 3.5, 2.5};
  info.X_W_camera.translate(Eigen::Vector3d(0.1, 0.2, 0.3));
  info.X_W_camera.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  info.X_B_camera.translate(Eigen::Vector3d(-0.05, 0.0, 0.01));
  info.joints = {0.1, -0.2, 0.3, -0.04, -0.02, -0.01};
  for (int f = 0; f < 2; ++f) {
    info.stamp_s = f / 30.0;
    writer.Add(SyntheticFrame(8, 6, f), info);
  }
  EXPECT_TRUE(fs::exists(dir / "rgb" / "000001.png"));
  EXPECT_TRUE(fs::exists(dir / "depth" / "000001.png"));
  EXPECT_TRUE(fs::exists(dir / "labels" / "000001.png"));
  EXPECT_FALSE(fs::exists(dir / "manifest.json"));  // fewer frames than a batch
  writer.Flush();
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();

  // The JSON itself, as the controller's replay tool parses it.
  std::ifstream in(dir / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m.at("depth_scale_m").get<double>(), 1e-4);
  EXPECT_EQ(m.at("labels").at("background"), 0);
  EXPECT_EQ(m.at("labels").at("liquid"), 2);
  EXPECT_EQ(m.at("labels").at("yellow_marker"), 5);
  ASSERT_EQ(m.at("frames").size(), 2u);
  const auto& f1 = m.at("frames").at(1);
  EXPECT_EQ(f1.at("index"), 1);
  EXPECT_EQ(f1.at("rgb"), "rgb/000001.png");
  EXPECT_EQ(f1.at("X_W_camera").size(), 16u);
  EXPECT_DOUBLE_EQ(f1.at("X_W_camera").at(3).get<double>(), 0.1);  // row-major: (0, 3) is x
  EXPECT_DOUBLE_EQ(f1.at("X_W_camera").at(15).get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(f1.at("intrinsics").at("fy").get<double>(), 501.5);
  EXPECT_DOUBLE_EQ(f1.at("joints").at(3).get<double>(), -0.04);

  const DatasetManifest back = ReadDatasetManifest(dir.string());
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(back.frames[1].info.stamp_s, 1.0 / 30.0);
  EXPECT_TRUE(back.frames[1].info.X_W_camera.isApprox(info.X_W_camera, 1e-15));
  EXPECT_TRUE(back.frames[1].info.X_B_camera.isApprox(info.X_B_camera, 1e-15));
  EXPECT_EQ(back.frames[1].info.joints, info.joints);
  const RenderOutput orig = SyntheticFrame(8, 6, 1);
  const RenderOutput img = ReadDatasetFrame(dir.string(), back.frames[1]);
  EXPECT_EQ(img.rgb, orig.rgb);
  EXPECT_EQ(img.labels, orig.labels);
  for (std::size_t i = 0; i < orig.depth_m.size(); ++i) {
    const double expect = orig.depth_m[i] > 6.5535f ? 0.0 : orig.depth_m[i];
    EXPECT_NEAR(img.depth_m[i], expect, 0.5 * kDepthQuantum_m + 1e-7) << i;
  }
  fs::remove_all(dir);
}

// The manifest lists the frames of every finished batch, then all of them once the
// writer flushes or goes.
TEST(DatasetWriter, WritesTheManifestPerBatchAndAtTheEnd) {
  const fs::path dir = fs::temp_directory_path() / "ctcr_test_render_dataset_batch";
  fs::remove_all(dir);
  {
    DatasetWriter writer(dir.string(), 2);
    for (int f = 0; f < 3; ++f) writer.Add(SyntheticFrame(4, 4, f), {});
    EXPECT_EQ(ReadDatasetManifest(dir.string()).frames.size(), 2u);
  }
  EXPECT_EQ(ReadDatasetManifest(dir.string()).frames.size(), 3u);
  EXPECT_THROW(DatasetWriter(dir.string(), 0), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(DatasetWriter, RejectsMismatchedBuffersAndMissingManifests) {
  const fs::path dir = fs::temp_directory_path() / "ctcr_test_render_dataset_bad";
  fs::remove_all(dir);
  DatasetWriter writer(dir.string());
  RenderOutput f = SyntheticFrame(4, 4, 0);
  f.depth_m.pop_back();
  EXPECT_THROW(writer.Add(f, {}), std::invalid_argument);
  EXPECT_THROW(ReadDatasetManifest(dir.string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctcr::engine::render
