#pragma once
// Frames to a video file through the ffmpeg command-line program: raw RGB8
// frames go down a pipe to `ffmpeg -f rawvideo`, which encodes H.264 in MP4
// (or Motion JPEG). ffmpeg is a run-time tool, not a library we link: it is
// looked up on PATH when a video is started (tools/bootstrap.sh installs it).

#include "engine/render/render_types.h"

#include <cstdint>
#include <string>
#include <sys/types.h>

namespace ctcr::engine::render {

enum class VideoCodec {
  kH264,   ///< libx264, yuv420p: MP4 files every player opens; width and height even
  kMjpeg,  ///< Motion JPEG, full-range 4:4:4: any size; use an .avi or .mkv path
};

struct VideoOptions {
  double fps = 30.0;                ///< frames per second of the file
  VideoCodec codec = VideoCodec::kH264;
  int quality = 18;                 ///< H.264 CRF (0 = lossless .. 51) or MJPEG q (2 = best .. 31)
  std::string program = "ffmpeg";   ///< name (looked up on PATH) or path of the encoder
};

/// The absolute path of `name` found on PATH (or `name` itself when it holds
/// a '/' and is executable); "" when there is none.
std::string FindProgram(const std::string& name);

/// One video being written. Frames go to ffmpeg as they are added; Close()
/// waits for the file to be complete.
class VideoWriter {
 public:
  /// Starts the encoder writing `path` (overwritten).
  /// @throws std::invalid_argument on a non-positive size or fps, a quality
  ///   out of range, or an odd size with H.264.
  /// @throws std::runtime_error naming the program when it is not on PATH,
  ///   or when it cannot be started.
  VideoWriter(std::string path, int width, int height, const VideoOptions& options = {});
  /// Closes the video if Close() was not called; errors are then dropped.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame of width x height RGB8 pixels, rows from the top.
  /// @throws std::runtime_error with the encoder's message if it has failed.
  void Add(const std::uint8_t* rgb);
  /// @throws std::invalid_argument if the frame's size differs from the video's.
  void Add(const RenderOutput& frame);
  /// Ends the stream and waits for the encoder.
  /// @throws std::runtime_error with the encoder's message if it failed.
  void Close();

  int frame_count() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void Fail(const std::string& what);
  std::string path_;
  int width_ = 0, height_ = 0;
  int frames_ = 0;
  int fd_ = -1;      ///< our end of the frame pipe
  int log_fd_ = -1;  ///< the encoder's stderr (an unlinked temporary file)
  pid_t pid_ = -1;
  std::string program_;
};

}  // namespace ctcr::engine::render
