// ctcr_replay on a dataset folder in the renderer's layout (written here from
// painted frames): one decision per frame, the same library as in the loop.
// argv[1] is the ctcr_replay executable.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robot/ctcr_model.h"
#include "robot/kinematics.h"
#include "synthetic_frames.h"

namespace {

std::string g_replay;

namespace fs = std::filesystem;
using ctcr::controller::testing::LiquidDisc;
using ctcr::controller::testing::Paint;
using ctcr::controller::testing::SyntheticScene;
using nlohmann::json;

constexpr int kFrames = 6;

std::string WriteDataset(bool with_liquid) {
  const fs::path dir = fs::temp_directory_path() /
                       ("ctcr_replay_test_" + std::to_string(::getpid()) + (with_liquid ? "_l" : "_e"));
  fs::remove_all(dir);
  for (const char* sub : {"rgb", "depth", "labels"}) fs::create_directories(dir / sub);
  const ctcr::robot::CtcrModel model;
  const ctcr::robot::Joints q = model.Home();
  const auto fk = ctcr::robot::SolveFk(model, q, nullptr);
  SyntheticScene s;
  s.tool.present = true;
  s.tool.p_B_tip = fk.X_B_tip.translation();
  s.tool.tangent_B = fk.X_B_tip.linear().col(2);
  if (with_liquid)
    s.liquid.push_back(LiquidDisc{0.0, s.tool.p_B_tip.z() - 0.004, 0.004, s.tool.p_B_tip.x() + 0.0035, true});
  json frames = json::array();
  for (int i = 0; i < kFrames; ++i) {
    const auto f = Paint(s, 0.1 * (i + 1));
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    cv::Mat rgb(540, 540, CV_8UC3, const_cast<std::uint8_t*>(f.frame.rgb.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((dir / "rgb" / name).string(), bgr);
    cv::Mat depth(540, 540, CV_16UC1);
    for (int k = 0; k < 540 * 540; ++k)
      depth.at<std::uint16_t>(k / 540, k % 540) = static_cast<std::uint16_t>(std::lround(f.frame.depth_m[k] / 1e-4));
    cv::imwrite((dir / "depth" / name).string(), depth);
    cv::Mat labels(540, 540, CV_8UC1);
    for (int k = 0; k < 540 * 540; ++k)
      labels.at<std::uint8_t>(k / 540, k % 540) = f.liquid.data[k] ? 2 : f.green.data[k] ? 4 : f.yellow.data[k] ? 5 : 1;
    cv::imwrite((dir / "labels" / name).string(), labels);
    json X = json::array(), Xw = json::array();
    const Eigen::Matrix4d m = s.calib.X_B_camera.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) { X.push_back(m(r, c)); Xw.push_back(r == c ? 1.0 : 0.0); }
    frames.push_back({{"index", i}, {"stamp_s", 0.1 * (i + 1)},
                      {"rgb", std::string("rgb/") + name}, {"depth", std::string("depth/") + name},
                      {"labels", std::string("labels/") + name},
                      {"intrinsics", {{"width", 540}, {"height", 540}, {"fx", s.calib.fx},
                                      {"fy", s.calib.fy}, {"cx", s.calib.cx}, {"cy", s.calib.cy}}},
                      {"X_W_camera", Xw}, {"X_B_camera", X},
                      {"joints", {q[0], q[1], q[2], q[3], q[4], q[5]}}});
  }
  std::ofstream(dir / "manifest.json") << json{{"depth_scale_m", 1e-4}, {"frames", frames}}.dump(1);
  return dir.string();
}

std::vector<json> Replay(const std::string& args) {
  std::vector<json> lines;
  FILE* p = ::popen((g_replay + " " + args + " 2>/dev/null").c_str(), "r");
  if (!p) return lines;
  char buf[8192];
  while (std::fgets(buf, sizeof buf, p)) lines.push_back(json::parse(buf));
  ::pclose(p);
  return lines;
}

TEST(Replay, OneDecisionPerRecordedFrame) {
  ASSERT_FALSE(g_replay.empty()) << "pass the ctcr_replay path as the first argument";
  const std::string dir = WriteDataset(true);
  const auto lines = Replay(dir + " --json --iou --joints commanded");
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(lines[0]["state"], "move_to_liquid") << lines[0].dump();
  for (const json& l : lines) {
    EXPECT_EQ(l["frame"], "fresh");
    // The PNG round trip is lossless: the painted masks come back exactly enough.
    EXPECT_GE(l["iou"]["liquid"].get<double>(), 0.95);
    EXPECT_GE(l["iou"]["green"].get<double>(), 0.9);
  }
  fs::remove_all(dir);
}

TEST(Replay, EmptyDatasetFinishesAfterConfirmation) {
  const std::string dir = WriteDataset(false);
  const auto lines = Replay(dir + " --json");
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
  // Default confirm_frames = 5: frames 0-3 confirm, frame 4 finishes.
  EXPECT_EQ(lines[3]["state"], "homing");
  EXPECT_EQ(lines[4]["state"], "finish_suction");
  fs::remove_all(dir);
}

TEST(Replay, MissingFolderFails) {
  FILE* p = ::popen((g_replay + " /nonexistent/ctcr 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  std::string out;
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  EXPECT_NE(::pclose(p), 0);
  EXPECT_NE(out.find("manifest.json"), std::string::npos) << out;
}

/// Exit status and stdout + stderr of ctcr_replay.
std::pair<int, std::string> RunReplay(const std::string& args) {
  FILE* p = ::popen((g_replay + " " + args + " 2>&1").c_str(), "r");
  if (!p) return {-1, ""};
  char buf[8192];
  std::string out;
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  return {::pclose(p), out};
}

// Issue 39: labels of another size were compared over the shorter buffer, 16-bit ones
// skipped without a word; both now fail naming the file.
TEST(Replay, LabelsOfAnotherSizeOrFormatAreRefused) {
  const std::string dir = WriteDataset(true);
  const std::string label = dir + "/labels/000002.png";
  cv::imwrite(label, cv::Mat(100, 100, CV_8UC1, cv::Scalar(2)));
  auto [status, out] = RunReplay(dir + " --json --iou --joints commanded");
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("000002.png is 100x100, its frame 540x540"), std::string::npos) << out;
  cv::imwrite(label, cv::Mat(540, 540, CV_16UC1, cv::Scalar(2)));
  std::tie(status, out) = RunReplay(dir + " --json --iou --joints commanded");
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("000002.png is not an 8-bit single-channel label PNG"), std::string::npos)
      << out;
  fs::remove_all(dir);
}

// A class that neither the labels nor the segmentation hold is absent (null), not IoU 1.
TEST(Replay, AnEmptyClassIsAbsentNotPerfect) {
  const std::string dir = WriteDataset(false);
  const auto lines = Replay(dir + " --json --iou --joints commanded");
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
  for (const json& l : lines) {
    EXPECT_TRUE(l["iou"]["liquid"].is_null()) << l.dump();
    EXPECT_TRUE(l["iou"]["green"].is_number()) << l.dump();  // the rings are in view
  }
  fs::remove_all(dir);
}

TEST(Replay, AManifestThatIsNotAnObjectIsNamed) {
  const std::string dir = WriteDataset(false);
  std::ofstream(dir + "/manifest.json") << "5\n";
  auto [status, out] = RunReplay(dir);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("manifest.json: expected a JSON object"), std::string::npos) << out;
  std::ofstream(dir + "/manifest.json") << "{ not json\n";
  std::tie(status, out) = RunReplay(dir);
  EXPECT_NE(out.find("manifest.json: not JSON"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) g_replay = argv[1];
  return RUN_ALL_TESTS();
}
