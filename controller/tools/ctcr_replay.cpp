// ctcr_replay DATASET_DIR: runs the controller over a folder of recorded
// frames (the renderer's dataset layout, engine/render/dataset_writer.h) and
// prints one decision per frame. The same library code runs on the simulator
// and on a live camera: this is the proof that it is hardware agnostic.
//
//   ctcr_replay out/dataset                 # recorded joints as the readings
//   ctcr_replay out/dataset --joints commanded --config plan.yaml --section controller
//   ctcr_replay out/dataset --iou           # also segmentation IoU against labels/

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "controller/blood_segmentation.h"
#include "controller/colour_segmenter.h"
#include "controller/controller.h"
#include "robot/ctcr_model.h"
#include "robot/tube_set.h"
#include "tools/config/config.h"

namespace {

using ctcr::controller::CameraCalibration;
using ctcr::controller::Frame;
using ctcr::controller::ImageMask;
using nlohmann::json;

Eigen::Isometry3d PoseFromRowMajor(const json& a, const std::string& what) {
  if (!a.is_array() || a.size() != 16) throw std::runtime_error(what + " must be 16 numbers");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a.at(4 * r + c).get<double>();
  Eigen::Isometry3d X;
  X.matrix() = m;
  return X;
}

CameraCalibration CalibrationFrom(const json& f) {
  const json& k = f.at("intrinsics");
  CameraCalibration c;
  c.width = k.at("width").get<int>();
  c.height = k.at("height").get<int>();
  c.fx = k.at("fx").get<double>();
  c.fy = k.at("fy").get<double>();
  c.cx = k.at("cx").get<double>();
  c.cy = k.at("cy").get<double>();
  c.X_B_camera = PoseFromRowMajor(f.at("X_B_camera"), "X_B_camera");
  // The simulator's datasets give the world pose too; its gravity is -z.
  if (f.contains("X_W_camera")) {
    const Eigen::Isometry3d X_W_camera = PoseFromRowMajor(f.at("X_W_camera"), "X_W_camera");
    c.gravity_B = c.X_B_camera.linear() * X_W_camera.linear().transpose() * -Eigen::Vector3d::UnitZ();
  }
  return c;
}

Frame LoadFrame(const std::string& dir, const json& f, double depth_scale_m) {
  const std::string rgb_path = dir + "/" + f.at("rgb").get<std::string>();
  const std::string depth_path = dir + "/" + f.at("depth").get<std::string>();
  cv::Mat bgr = cv::imread(rgb_path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("cannot read " + rgb_path);
  cv::Mat depth = cv::imread(depth_path, cv::IMREAD_UNCHANGED);
  if (depth.empty() || depth.type() != CV_16UC1)
    throw std::runtime_error(depth_path + " is missing or not a 16-bit single-channel PNG");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Frame frame;
  frame.width = rgb.cols;
  frame.height = rgb.rows;
  frame.stamp_s = f.at("stamp_s").get<double>();
  frame.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  frame.depth_m.resize(depth.total());
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u)
      frame.depth_m[static_cast<std::size_t>(v) * depth.cols + u] =
          static_cast<float>(depth.at<std::uint16_t>(v, u) * depth_scale_m);  // 0 stays invalid
  return frame;
}

/// IoU of a class, or nullopt where neither mask holds a pixel of it: an empty class
/// is absent from the frame, not a perfect 1.0.
std::optional<double> ClassIou(const ImageMask& found, const ImageMask& truth) {
  if (found.Count() == 0 && truth.Count() == 0) return std::nullopt;
  return ctcr::controller::IntersectionOverUnion(found, truth);
}

/// The frame's label image: 8-bit single-channel and the frame's size, else an error
/// naming the file (a mismatched image was compared over the shorter one, a 16-bit one
/// skipped without a word).
cv::Mat LoadLabels(const std::string& path, const Frame& frame) {
  const cv::Mat labels = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (labels.empty()) throw std::runtime_error("cannot read labels " + path);
  if (labels.type() != CV_8UC1)
    throw std::runtime_error(path + " is not an 8-bit single-channel label PNG (OpenCV type " +
                             std::to_string(labels.type()) + ")");
  if (labels.cols != frame.width || labels.rows != frame.height)
    throw std::runtime_error(path + " is " + std::to_string(labels.cols) + "x" +
                             std::to_string(labels.rows) + ", its frame " +
                             std::to_string(frame.width) + "x" + std::to_string(frame.height));
  return labels;
}

/// The manifest, or an error naming the file (a manifest that is not a JSON object
/// said only "cannot use at() with number").
json LoadManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  json manifest;
  try {
    manifest = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
  if (!manifest.is_object() || !manifest.contains("frames") || !manifest.at("frames").is_array())
    throw std::runtime_error(path + ": expected a JSON object with a \"frames\" list");
  return manifest;
}

ImageMask LabelMask(const cv::Mat& labels, int value) {
  ImageMask m = ImageMask::Zeros(labels.cols, labels.rows);
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u)
      m.data[static_cast<std::size_t>(v) * labels.cols + u] = labels.at<std::uint8_t>(v, u) == value;
  return m;
}

// Segmentation IoU of one frame against its labels/ image (liquid 2, green 4, yellow 5).
struct FrameIou {
  bool have = false;
  std::optional<double> liquid, green, yellow;  // empty: the class is absent from the frame
};

FrameIou LabelIou(const std::string& dir, const json& f, const Frame& frame, const CameraCalibration& calib,
                  const ctcr::controller::ControllerConfig& config,
                  const ctcr::controller::ColourSegmenter& segmenter) {
  FrameIou out;
  if (!f.contains("labels") || f.at("labels").get<std::string>().empty()) return out;
  const cv::Mat labels = LoadLabels(dir + "/" + f.at("labels").get<std::string>(), frame);
  const auto blood = ctcr::controller::SegmentBlood(frame, calib, config.blood);
  const auto masks = segmenter.Segment(frame);
  out.liquid = ClassIou(blood.liquid, LabelMask(labels, 2));
  out.green = ClassIou(masks.green, LabelMask(labels, 4));
  out.yellow = ClassIou(masks.yellow, LabelMask(labels, 5));
  out.have = true;
  return out;
}

void PrintJson(int index, const ctcr::controller::Decision& d, const FrameIou& fi) {
  const auto iou_json = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  const auto& det = d.detections;
  json o = {{"index", index},
            {"stamp_s", d.stamp_s},
            {"state", ToString(d.state)},
            {"frame", ToString(det.frame_status)},
            {"command", ToString(d.command.kind)},
            {"direction_B", {d.command.direction_B.x(), d.command.direction_B.y(), d.command.direction_B.z()}},
            {"step_mm", d.command.step_m * 1e3},
            {"liquid_px", det.liquid_px},
            {"regions", det.region_count},
            {"excluded_regions", det.excluded_regions},
            {"target_hidden", det.target_hidden},
            {"green_px", det.green_px},
            {"yellow_px", det.yellow_px},
            {"tip_source", det.tip_source},
            {"p_B_tip_mm", {det.p_B_tip.x() * 1e3, det.p_B_tip.y() * 1e3, det.p_B_tip.z() * 1e3}},
            {"liquid_px_around_tip", det.liquid_px_around_tip},
            {"target_px", {det.target_px.x(), det.target_px.y()}},
            {"p_B_target_mm", {det.p_B_target.x() * 1e3, det.p_B_target.y() * 1e3, det.p_B_target.z() * 1e3}},
            {"ik_converged", d.ik_converged},
            {"reason", d.reason}};
  if (fi.have)
    o["iou"] = {{"liquid", iou_json(fi.liquid)}, {"green", iou_json(fi.green)}, {"yellow", iou_json(fi.yellow)}};
  std::cout << o.dump() << "\n";
}

void PrintText(int index, const ctcr::controller::Decision& d, const FrameIou& fi) {
  const auto iou_text = [](const std::optional<double>& v) {
    char b[16];
    std::snprintf(b, sizeof b, "%.3f", v.value_or(0.0));
    return v ? std::string(b) : std::string("absent");
  };
  const auto& det = d.detections;
  std::printf("%6d %9.3f %-15s %-8s dir=(%+.2f %+.2f %+.2f) step=%.2fmm liquid=%dpx/%d "
              "green=%d yellow=%d around_tip=%d tip=%s | %s",
              index, d.stamp_s, ToString(d.state), ToString(d.command.kind), d.command.direction_B.x(),
              d.command.direction_B.y(), d.command.direction_B.z(), d.command.step_m * 1e3, det.liquid_px,
              det.region_count, det.green_px, det.yellow_px, det.liquid_px_around_tip, det.tip_source.c_str(),
              d.reason.c_str());
  if (fi.have)
    std::printf(" | IoU liquid %s green %s yellow %s", iou_text(fi.liquid).c_str(), iou_text(fi.green).c_str(),
                iou_text(fi.yellow).c_str());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run the controller over a recorded dataset folder; one decision per frame"};
  std::string dir, config_path, section = "controller", tubes_path, joints_mode = "recorded";
  bool iou = false, as_json = false, wait_for_motion = false;
  app.add_option("DATASET_DIR", dir, "Folder with manifest.json, rgb/, depth/ (labels/)")
      ->required();
  app.add_option("--config", config_path, "YAML file with the controller settings");
  app.add_option("--section", section, "Top-level key of the controller settings ('' = whole file)");
  app.add_option("--tubes", tubes_path, "YAML tube set for the nominal model (default: Table I)");
  app.add_option("--joints", joints_mode, "Joint readings: recorded (manifest) or commanded "
                                          "(the controller's own targets, a perfect plant)")
      ->check(CLI::IsMember({"recorded", "commanded"}));
  app.add_flag("--wait-for-motion", wait_for_motion,
               "Keep the 'previous motion done' gate (recorded joints rarely match our targets)");
  app.add_flag("--iou", iou, "Print segmentation IoU against labels/ per frame");
  app.add_flag("--json", as_json, "One JSON object per line instead of text");
  CLI11_PARSE(app, argc, argv);

  try {
    const json manifest = LoadManifest(dir + "/manifest.json");
    const double depth_scale_m = manifest.value("depth_scale_m", 1e-4);
    const json& frames = manifest.at("frames");
    if (frames.empty()) throw std::runtime_error(dir + "/manifest.json lists no frames");

    ctcr::controller::ControllerConfig config;
    if (!config_path.empty())
      config = ctcr::config::LoadYamlFile<ctcr::controller::ControllerConfig>(config_path, section);
    if (!wait_for_motion && joints_mode == "recorded") {
      // The recording's joints follow another controller's targets, not ours.
      config.motion_done_tolerance_rad = 1.0;
      config.motion_done_tolerance_mm = 50.0;
    }
    const ctcr::robot::TubeSet tubes =
        tubes_path.empty() ? ctcr::robot::TubeSet{}
                           : ctcr::config::LoadYamlFile<ctcr::robot::TubeSet>(tubes_path);
    const ctcr::robot::CtcrModel model(tubes);
    const CameraCalibration calib = CalibrationFrom(frames.front());
    ctcr::controller::Controller controller(config, calib, model);
    const ctcr::controller::ColourSegmenter segmenter(config.colour_segmenter);

    ctcr::robot::Joints q = model.Home();
    for (const json& f : frames) {
      const int index = f.value("index", 0);
      if (joints_mode == "recorded") {
        const json& j = f.at("joints");
        for (int i = 0; i < 6; ++i) q[i] = j.at(i).get<double>();
      }
      const Frame frame = LoadFrame(dir, f, depth_scale_m);
      const ctcr::controller::Decision d = controller.Step(&frame, q);
      if (joints_mode == "commanded") q = d.q_target;

      const FrameIou fi = iou ? LabelIou(dir, f, frame, calib, config, segmenter) : FrameIou{};
      if (as_json) {
        PrintJson(index, d, fi);
      } else {
        PrintText(index, d, fi);
      }
    }
    const auto& s = controller.status();
    std::fprintf(stderr,
                 "replayed %d frames: final state %s, fresh %d, implausible %d, invalid %d, "
                 "IK failures %d, homing %d, actions %d\n",
                 s.steps, ToString(controller.state()), s.fresh_frames, s.implausible_frames,
                 s.invalid_frames, s.ik_failures, controller.memory().homing_count,
                 controller.memory().actions);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ctcr_replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
