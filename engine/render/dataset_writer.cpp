#include "engine/render/dataset_writer.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include <unistd.h>

namespace ctcr::engine::render {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

constexpr double kMaxDepthUnits = 65535.0;  // uint16 range

std::string FrameName(int index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.png", index);
  return buf;
}

json PoseJson(const Eigen::Isometry3d& X) {
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(X.matrix()(r, c));
  return a;
}

Eigen::Isometry3d PoseFrom(const json& a, const std::string& where) {
  if (!a.is_array() || a.size() != 16)
    throw std::runtime_error(where + ": expected 16 numbers (row-major 4x4)");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X.matrix()(r, c) = a.at(4 * r + c).get<double>();
  return X;
}

void WritePng(const fs::path& path, const cv::Mat& img) {
  if (!cv::imwrite(path.string(), img))
    throw std::runtime_error("DatasetWriter: could not write " + path.string());
}

}  // namespace

DatasetWriter::DatasetWriter(std::string folder, int manifest_batch)
    : folder_(std::move(folder)), batch_(manifest_batch) {
  if (manifest_batch < 1)
    throw std::invalid_argument("DatasetWriter: manifest_batch must be >= 1, got " +
                                std::to_string(manifest_batch));
  std::error_code ec;
  for (const char* sub : {"rgb", "depth", "labels"}) {
    fs::create_directories(fs::path(folder_) / sub, ec);
    if (ec)
      throw std::runtime_error("DatasetWriter: cannot create " + (fs::path(folder_) / sub).string() +
                               ": " + ec.message());
  }
}

void DatasetWriter::Add(const RenderOutput& f, const DatasetFrameInfo& info) {
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  if (f.width <= 0 || f.height <= 0 || f.rgb.size() != 3 * n || f.depth_m.size() != n ||
      (!f.labels.empty() && f.labels.size() != n))
    throw std::invalid_argument("DatasetWriter::Add: buffers do not match " +
                                std::to_string(f.width) + "x" + std::to_string(f.height));
  const int index = frame_count();
  const std::string name = FrameName(index);
  DatasetFrameRecord rec;
  rec.index = index;
  rec.info = info;
  rec.rgb = "rgb/" + name;
  rec.depth = "depth/" + name;
  // RGB: OpenCV writes BGR.
  cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  WritePng(fs::path(folder_) / rec.rgb, bgr);
  cv::Mat depth(f.height, f.width, CV_16UC1);
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const double units = std::round(f.depth_m[v * f.width + u] / kDatasetDepthScale_m);
      depth.at<std::uint16_t>(v, u) =
          (units > 0.0 && units <= kMaxDepthUnits) ? static_cast<std::uint16_t>(units) : 0;
    }
  WritePng(fs::path(folder_) / rec.depth, depth);
  if (!f.labels.empty()) {
    rec.labels = "labels/" + name;
    cv::Mat lab(f.height, f.width, CV_8UC1, const_cast<std::uint8_t*>(f.labels.data()));
    WritePng(fs::path(folder_) / rec.labels, lab);
  }
  manifest_.frames.push_back(rec);
  if (manifest_.frames.size() % static_cast<std::size_t>(batch_) == 0) Flush();
}

DatasetWriter::~DatasetWriter() {
  try {
    Flush();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "DatasetWriter: %s\n", e.what());  // a destructor may not throw
  }
}

void DatasetWriter::Flush() {
  if (written_ == manifest_.frames.size()) return;
  WriteManifest();
  written_ = manifest_.frames.size();
}

void DatasetWriter::WriteManifest() const {
  json m;
  m["depth_scale_m"] = manifest_.depth_scale_m;
  json labels = json::object();
  for (int i = 0; i < kLabelCount; ++i) labels[LabelName(static_cast<Label>(i))] = i;
  m["labels"] = labels;
  json frames = json::array();
  for (const auto& r : manifest_.frames) {
    const auto& k = r.info.intrinsics;
    json fr;
    fr["index"] = r.index;
    fr["stamp_s"] = r.info.stamp_s;
    fr["rgb"] = r.rgb;
    fr["depth"] = r.depth;
    fr["labels"] = r.labels;
    fr["intrinsics"] = {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
                        {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
    fr["X_W_camera"] = PoseJson(r.info.X_W_camera);
    fr["X_B_camera"] = PoseJson(r.info.X_B_camera);
    fr["joints"] = r.info.joints;
    frames.push_back(fr);
  }
  m["frames"] = frames;
  const fs::path final_path = fs::path(folder_) / "manifest.json";
  // Host and pid in the temporary name: writers on a shared file system never meet.
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  const fs::path tmp = fs::path(folder_) / ("manifest.json.tmp." + std::string(host) + "." +
                                            std::to_string(static_cast<long>(getpid())));
  {
    std::ofstream out(tmp);
    out << m.dump(1) << "\n";
    if (!out) throw std::runtime_error("DatasetWriter: could not write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, final_path, ec);  // atomic on POSIX: readers see the old or the new file
  if (ec) throw std::runtime_error("DatasetWriter: rename to " + final_path.string() + ": " + ec.message());
}

bool DatasetWriter::WriteVideo(double fps) const {
  VideoOptions options;
  options.fps = fps;
  return !WriteVideo(options).empty();
}

std::string DatasetWriter::WriteVideo(const VideoOptions& options) const {
  if (manifest_.frames.empty() || FindProgram(options.program).empty()) return "";
  const fs::path path =
      fs::path(folder_) / (options.codec == VideoCodec::kMjpeg ? "video.avi" : "video.mp4");
  std::unique_ptr<VideoWriter> video;
  cv::Mat rgb;
  for (const DatasetFrameRecord& r : manifest_.frames) {
    const fs::path png = fs::path(folder_) / r.rgb;
    const cv::Mat bgr = cv::imread(png.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error("DatasetWriter::WriteVideo: cannot read " + png.string());
    if (!video) video = std::make_unique<VideoWriter>(path.string(), bgr.cols, bgr.rows, options);
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    RenderOutput frame;
    frame.width = rgb.cols;
    frame.height = rgb.rows;
    frame.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
    video->Add(frame);  // throws on a frame of another size
  }
  video->Close();
  return path.string();
}

DatasetManifest ReadDatasetManifest(const std::string& folder) {
  const fs::path path = fs::path(folder) / "manifest.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("ReadDatasetManifest: cannot open " + path.string());
  json m;
  try {
    m = json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error("ReadDatasetManifest: " + path.string() + ": " + e.what());
  }
  DatasetManifest out;
  try {
    out.depth_scale_m = m.at("depth_scale_m").get<double>();
    const json& frames = m.at("frames");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const json& f = frames.at(i);
      const std::string where = path.string() + ": frames[" + std::to_string(i) + "]";
      DatasetFrameRecord r;
      r.index = f.at("index").get<int>();
      r.info.stamp_s = f.at("stamp_s").get<double>();
      r.rgb = f.at("rgb").get<std::string>();
      r.depth = f.at("depth").get<std::string>();
      r.labels = f.value("labels", std::string());
      const json& k = f.at("intrinsics");
      r.info.intrinsics = {k.at("width").get<int>(), k.at("height").get<int>(),
                           k.at("fx").get<double>(), k.at("fy").get<double>(),
                           k.at("cx").get<double>(), k.at("cy").get<double>()};
      r.info.X_W_camera = PoseFrom(f.at("X_W_camera"), where + ".X_W_camera");
      r.info.X_B_camera = PoseFrom(f.at("X_B_camera"), where + ".X_B_camera");
      const json& q = f.at("joints");
      if (!q.is_array() || q.size() != 6)
        throw std::runtime_error(where + ".joints: expected 6 numbers");
      for (int j = 0; j < 6; ++j) r.info.joints[j] = q.at(j).get<double>();
      out.frames.push_back(r);
    }
  } catch (const json::exception& e) {
    throw std::runtime_error("ReadDatasetManifest: " + path.string() + ": " + e.what());
  }
  return out;
}

RenderOutput ReadDatasetFrame(const std::string& folder, const DatasetFrameRecord& r) {
  auto load = [&](const std::string& rel, int flags, int type) {
    const fs::path p = fs::path(folder) / rel;
    cv::Mat m = cv::imread(p.string(), flags);
    if (m.empty()) throw std::runtime_error("ReadDatasetFrame: cannot read " + p.string());
    if (m.type() != type) throw std::runtime_error("ReadDatasetFrame: unexpected format in " + p.string());
    return m;
  };
  RenderOutput f;
  cv::Mat bgr = load(r.rgb, cv::IMREAD_COLOR, CV_8UC3);
  f.width = bgr.cols;
  f.height = bgr.rows;
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  f.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  cv::Mat d = load(r.depth, cv::IMREAD_UNCHANGED, CV_16UC1);
  f.depth_m.resize(d.total());
  for (int v = 0; v < d.rows; ++v)
    for (int u = 0; u < d.cols; ++u)
      f.depth_m[v * d.cols + u] = static_cast<float>(d.at<std::uint16_t>(v, u) * kDatasetDepthScale_m);
  if (!r.labels.empty()) {
    cv::Mat l = load(r.labels, cv::IMREAD_UNCHANGED, CV_8UC1);
    f.labels.assign(l.data, l.data + l.total());
  }
  return f;
}

}  // namespace ctcr::engine::render
