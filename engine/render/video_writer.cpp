#include "engine/render/video_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace ctcr::engine::render {
namespace {

bool IsExecutableFile(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

std::string Number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", x);
  return buf;
}

// The encoder's last words (its stderr), trimmed to the end.
std::string ReadLog(int fd) {
  if (fd < 0) return "";
  std::string text;
  char buf[4096];
  if (::lseek(fd, 0, SEEK_SET) < 0) return "";
  for (ssize_t n; (n = ::read(fd, buf, sizeof(buf))) > 0;) text.append(buf, static_cast<std::size_t>(n));
  constexpr std::size_t kKeep = 2000;
  if (text.size() > kKeep) text = "..." + text.substr(text.size() - kKeep);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

}  // namespace

std::string FindProgram(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return IsExecutableFile(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    if (!dir.empty()) {
      const std::string candidate = dir + "/" + name;
      if (IsExecutableFile(candidate)) return candidate;
    }
    start = end + 1;
  }
  return "";
}

VideoWriter::VideoWriter(std::string path, int width, int height, const VideoOptions& o)
    : path_(std::move(path)), width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("VideoWriter: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive");
  if (!(o.fps > 0.0) || !(o.fps <= 1000.0))
    throw std::invalid_argument("VideoWriter: fps = " + Number(o.fps) + " must be in (0, 1000]");
  const bool h264 = o.codec == VideoCodec::kH264;
  if (h264 && (o.quality < 0 || o.quality > 51))
    throw std::invalid_argument("VideoWriter: H.264 quality (CRF) = " + std::to_string(o.quality) +
                                " must be in [0, 51]");
  if (!h264 && (o.quality < 2 || o.quality > 31))
    throw std::invalid_argument("VideoWriter: MJPEG quality (q) = " + std::to_string(o.quality) +
                                " must be in [2, 31]");
  if (h264 && (width % 2 != 0 || height % 2 != 0))
    throw std::invalid_argument("VideoWriter: H.264 (yuv420p) needs an even width and height, got " +
                                std::to_string(width) + "x" + std::to_string(height) +
                                " (use VideoCodec::kMjpeg)");
  program_ = FindProgram(o.program);
  if (program_.empty())
    throw std::runtime_error("VideoWriter: the program '" + o.program +
                             "' was not found on PATH, so " + path_ +
                             " cannot be written (install it: apt-get install ffmpeg; "
                             "tools/bootstrap.sh lists it)");

  std::vector<std::string> args = {program_, "-hide_banner", "-nostats", "-loglevel", "error",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24",
                                   "-video_size", std::to_string(width) + "x" + std::to_string(height),
                                   "-framerate", Number(o.fps), "-i", "pipe:0", "-an"};
  if (h264) {
    args.insert(args.end(), {"-c:v", "libx264", "-preset", "veryfast", "-crf",
                             std::to_string(o.quality), "-pix_fmt", "yuv420p", "-movflags",
                             "+faststart"});
  } else {
    args.insert(args.end(), {"-c:v", "mjpeg", "-q:v", std::to_string(o.quality), "-pix_fmt",
                             "yuvj444p"});
  }
  // One encoder thread: the same bytes on every machine, and no core taken
  // from the simulation.
  args.insert(args.end(), {"-threads", "1", "-y", path_});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // A socket rather than a pipe: send(MSG_NOSIGNAL) turns a dead encoder into
  // an error code instead of a SIGPIPE that would kill this process.
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("VideoWriter: socketpair: ") + std::strerror(errno));
  std::string log_name =
      (std::filesystem::temp_directory_path() / "ctcr_video_log_XXXXXX").string();
  log_fd_ = ::mkostemp(log_name.data(), O_CLOEXEC);
  if (log_fd_ >= 0) ::unlink(log_name.c_str());
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, sv[1], 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  if (log_fd_ >= 0) posix_spawn_file_actions_adddup2(&fa, log_fd_, 2);
  const int err = ::posix_spawn(&pid_, program_.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(sv[1]);
  if (err != 0) {
    ::close(sv[0]);
    if (log_fd_ >= 0) ::close(log_fd_);
    log_fd_ = -1;
    pid_ = -1;
    throw std::runtime_error("VideoWriter: cannot start " + program_ + ": " + std::strerror(err));
  }
  fd_ = sv[0];
}

VideoWriter::~VideoWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (pid_ > 0) {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  if (log_fd_ >= 0) ::close(log_fd_);
}

void VideoWriter::Fail(const std::string& what) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  int status = 0;
  if (pid_ > 0)
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  pid_ = -1;
  const std::string log = ReadLog(log_fd_);
  throw std::runtime_error("VideoWriter: " + what + " (" + program_ + " writing " + path_ + ")" +
                           (log.empty() ? "" : ": " + log));
}

void VideoWriter::Add(const std::uint8_t* rgb) {
  if (fd_ < 0) throw std::runtime_error("VideoWriter: " + path_ + " is closed");
  std::size_t left = static_cast<std::size_t>(width_) * height_ * 3;
  while (left > 0) {
    const ssize_t n = ::send(fd_, rgb, left, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail(std::string("the encoder stopped taking frames: ") + std::strerror(errno));
    }
    rgb += n;
    left -= static_cast<std::size_t>(n);
  }
  ++frames_;
}

void VideoWriter::Add(const RenderOutput& frame) {
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgb.size() != static_cast<std::size_t>(width_) * height_ * 3)
    throw std::invalid_argument("VideoWriter::Add: a " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + " frame for a " +
                                std::to_string(width_) + "x" + std::to_string(height_) + " video");
  Add(frame.rgb.data());
}

void VideoWriter::Close() {
  if (pid_ <= 0) return;
  ::close(fd_);  // end of stream
  fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0) {
    if (errno != EINTR) {
      pid_ = -1;
      throw std::runtime_error(std::string("VideoWriter: waitpid: ") + std::strerror(errno));
    }
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string log = ReadLog(log_fd_);
    throw std::runtime_error("VideoWriter: " + program_ + " failed (" +
                             (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                                : "killed by signal " + std::to_string(WTERMSIG(status))) +
                             ") writing " + path_ + (log.empty() ? "" : ": " + log));
  }
}

}  // namespace ctcr::engine::render
