#pragma once
// Dataset export: a folder that segmentation trainers (and the controller's
// replay tool) read directly:
//   rgb/NNNNNN.png     RGB8
//   depth/NNNNNN.png   16-bit, units of depth_scale_m (0.1 mm), 0 = invalid
//   labels/NNNNNN.png  8-bit Label values
//   manifest.json      { "depth_scale_m": 0.0001,
//                        "labels": {"background": 0, ..., "yellow_marker": 5},
//                        "frames": [ { "index", "stamp_s", "rgb", "depth", "labels",
//                                      "intrinsics": {width, height, fx, fy, cx, cy},
//                                      "X_W_camera": [16, row-major],
//                                      "X_B_camera": [16, row-major],
//                                      "joints": [alpha_i, alpha_m, alpha_o (rad),
//                                                 beta_i, beta_m, beta_o (m)] } ] }
//   video.mp4          optional, WriteVideo(): the RGB frames as H.264
// The manifest is rewritten atomically (temp file + rename) after every frame,
// so a reader never sees a half-written one.

#include "engine/render/render_types.h"
#include "engine/render/video_writer.h"

#include <array>
#include <string>
#include <vector>

namespace ctcr::engine::render {

inline constexpr double kDatasetDepthScale_m = 1e-4;  ///< 0.1 mm per depth PNG unit

/// Per-frame metadata written beside the images.
struct DatasetFrameInfo {
  double stamp_s = 0.0;  ///< sim time, s
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_W_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_B_camera = Eigen::Isometry3d::Identity();  ///< camera in robot base frame
  std::array<double, 6> joints{};  ///< alpha rad x3, beta m x3
};

/// One manifest entry as read back (paths relative to the dataset folder).
struct DatasetFrameRecord {
  int index = 0;
  std::string rgb, depth, labels;  ///< relative paths ("" when absent)
  DatasetFrameInfo info;
};

struct DatasetManifest {
  double depth_scale_m = kDatasetDepthScale_m;
  std::vector<DatasetFrameRecord> frames;
};

class DatasetWriter {
 public:
  /// Creates `folder` and its rgb/, depth/, labels/ subfolders. manifest.json is
  /// written after every `manifest_batch`-th frame, by Flush and on destruction:
  /// rewritten whole after each frame, a long recording's writes grew with the
  /// square of its frames. A run killed meanwhile leaves its last batch's PNGs
  /// beside a manifest that lists the frames before them.
  /// @throws std::runtime_error if they cannot be created.
  /// @throws std::invalid_argument if manifest_batch < 1.
  explicit DatasetWriter(std::string folder, int manifest_batch = 64);
  ~DatasetWriter();
  /// Writes the frame's PNGs (labels only when frame.labels is non-empty), and
  /// the manifest at the end of a batch. Depth beyond 6.5535 m is stored as invalid.
  /// @throws std::invalid_argument if the buffers do not match width x height.
  /// @throws std::runtime_error on a write failure.
  void Add(const RenderOutput& frame, const DatasetFrameInfo& info);
  /// Writes manifest.json with every frame added so far (nothing when it has them).
  /// @throws std::runtime_error on a write failure.
  void Flush();
  int frame_count() const { return static_cast<int>(manifest_.frames.size()); }
  const std::string& folder() const { return folder_; }

  /// Encodes the rgb/ frames written so far, in order, as folder/video.mp4
  /// (H.264) at `fps` through the ffmpeg program (see video_writer.h).
  /// Returns false, writing nothing, when ffmpeg is not on PATH (the PNGs
  /// stay the record; tools/bootstrap.sh installs ffmpeg) or there is no frame.
  /// @throws std::runtime_error if a frame cannot be read back or ffmpeg fails.
  bool WriteVideo(double fps) const;
  /// As above with the codec and encoder given: folder/video.mp4 for H.264,
  /// folder/video.avi for Motion JPEG. @return the file written, "" when not.
  std::string WriteVideo(const VideoOptions& options) const;

 private:
  void WriteManifest() const;
  std::string folder_;
  int batch_;
  std::size_t written_ = 0;  ///< frames the manifest on disk lists
  DatasetManifest manifest_;
};

/// Parses folder/manifest.json.
/// @throws std::runtime_error naming the file and the missing/bad key.
DatasetManifest ReadDatasetManifest(const std::string& folder);

/// Reads one frame's images back into a RenderOutput (depth in metres).
/// @throws std::runtime_error if an image is missing or has the wrong format.
RenderOutput ReadDatasetFrame(const std::string& folder, const DatasetFrameRecord& record);

}  // namespace ctcr::engine::render
