// Trial videos through the ffmpeg program (engine/render/video_writer.h and
// DatasetWriter::WriteVideo): frame count, size, rate and content read back
// with ffprobe / ffmpeg; clear errors when the program is missing or fails.
#include "engine/render/dataset_writer.h"
#include "engine/render/video_writer.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

namespace ctcr::engine::render {
namespace {
namespace fs = std::filesystem;

// Solid colours survive H.264's 4:2:0 and MJPEG's quantisation to within a
// few 8-bit levels at the default qualities; 8 is well clear of that and far
// below the 15+ levels between successive test frames.
constexpr double kColourTol = 8.0;
constexpr int kFrames = 12;

#define SKIP_WITHOUT_FFMPEG()                                                            \
  if (FindProgram("ffmpeg").empty() || FindProgram("ffprobe").empty())                   \
  GTEST_SKIP() << "ffmpeg/ffprobe not on PATH (tools/bootstrap.sh installs the ffmpeg "  \
                  "package); the video tests need them"

std::array<std::uint8_t, 3> ColourOf(int frame) {
  return {static_cast<std::uint8_t>(20 + 17 * frame), static_cast<std::uint8_t>(230 - 15 * frame),
          static_cast<std::uint8_t>(60 + 11 * frame)};
}

RenderOutput SolidFrame(int w, int h, int index) {
  RenderOutput f;
  f.width = w;
  f.height = h;
  const auto c = ColourOf(index);
  for (int i = 0; i < w * h; ++i) f.rgb.insert(f.rgb.end(), c.begin(), c.end());
  f.depth_m.assign(static_cast<std::size_t>(w) * h, 0.2f);
  return f;
}

std::string Run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), p)) > 0;) out.append(buf, n);
  ::pclose(p);
  return out;
}

// ffprobe's view of the first video stream: width, height, nb_read_frames, r_frame_rate.
std::map<std::string, std::string> Probe(const fs::path& file) {
  const std::string text =
      Run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
          "stream=width,height,nb_read_frames,r_frame_rate -of default=noprint_wrappers=1 '" +
          file.string() + "'");
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  return kv;
}

// Every frame decoded back: its mean colour matches the one written there.
void ExpectFrameColours(const fs::path& file, int w, int h, int frames) {
  const std::string raw = Run("ffmpeg -v error -i '" + file.string() + "' -f rawvideo -pix_fmt rgb24 -");
  const std::size_t frame_bytes = static_cast<std::size_t>(w) * h * 3;
  ASSERT_EQ(raw.size(), frame_bytes * frames) << file;
  for (int f = 0; f < frames; ++f) {
    double sum[3] = {0, 0, 0};
    for (std::size_t i = 0; i < frame_bytes; ++i)
      sum[i % 3] += static_cast<std::uint8_t>(raw[f * frame_bytes + i]);
    const auto c = ColourOf(f);
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(sum[ch] / (w * h), c[ch], kColourTol) << "frame " << f << " channel " << ch;
  }
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(Video, MissingProgramIsNamedInTheError) {
  VideoOptions o;
  o.program = "ctcr-no-such-ffmpeg";
  try {
    VideoWriter v((fs::temp_directory_path() / "ctcr_never.mp4").string(), 64, 48, o);
    FAIL() << "no error without the encoder";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'ctcr-no-such-ffmpeg' was not found on PATH"), std::string::npos) << what;
  }
  EXPECT_EQ(FindProgram("ctcr-no-such-ffmpeg"), "");
  EXPECT_EQ(FindProgram("sh").empty(), false);  // POSIX guarantees a shell on PATH
}

TEST(Video, RejectsBadArguments) {
  const std::string path = (fs::temp_directory_path() / "ctcr_bad.mp4").string();
  EXPECT_THROW(VideoWriter(path, 63, 48), std::invalid_argument);  // H.264 4:2:0 needs even sizes
  EXPECT_THROW(VideoWriter(path, 0, 48), std::invalid_argument);
  VideoOptions o;
  o.fps = 0.0;
  EXPECT_THROW(VideoWriter(path, 64, 48, o), std::invalid_argument);
  o.fps = 30.0;
  o.quality = 60;
  EXPECT_THROW(VideoWriter(path, 64, 48, o), std::invalid_argument);
}

TEST(Video, H264FileHasEveryFrameAtItsSizeAndRate) {
  SKIP_WITHOUT_FFMPEG();
  const fs::path file = FreshDir("ctcr_test_video_h264") / "trial.mp4";
  constexpr int kW = 64, kH = 48;
  VideoOptions o;
  o.fps = 25.0;
  VideoWriter v(file.string(), kW, kH, o);
  for (int f = 0; f < kFrames; ++f) v.Add(SolidFrame(kW, kH, f));
  EXPECT_THROW(v.Add(SolidFrame(kW + 2, kH, 0)), std::invalid_argument);
  v.Close();
  EXPECT_EQ(v.frame_count(), kFrames);
  const auto p = Probe(file);
  EXPECT_EQ(p.count("width") ? p.at("width") : "", std::to_string(kW));
  EXPECT_EQ(p.count("height") ? p.at("height") : "", std::to_string(kH));
  EXPECT_EQ(p.count("nb_read_frames") ? p.at("nb_read_frames") : "", std::to_string(kFrames));
  EXPECT_EQ(p.count("r_frame_rate") ? p.at("r_frame_rate") : "", "25/1");
  ExpectFrameColours(file, kW, kH, kFrames);
  fs::remove_all(file.parent_path());
}

TEST(Video, MjpegTakesOddSizes) {
  SKIP_WITHOUT_FFMPEG();
  const fs::path file = FreshDir("ctcr_test_video_mjpeg") / "trial.avi";
  constexpr int kW = 63, kH = 47;
  VideoOptions o;
  o.codec = VideoCodec::kMjpeg;
  o.quality = 2;
  VideoWriter v(file.string(), kW, kH, o);
  for (int f = 0; f < kFrames; ++f) v.Add(SolidFrame(kW, kH, f));
  v.Close();
  const auto p = Probe(file);
  EXPECT_EQ(p.count("width") ? p.at("width") : "", std::to_string(kW));
  EXPECT_EQ(p.count("height") ? p.at("height") : "", std::to_string(kH));
  EXPECT_EQ(p.count("nb_read_frames") ? p.at("nb_read_frames") : "", std::to_string(kFrames));
  ExpectFrameColours(file, kW, kH, kFrames);
  fs::remove_all(file.parent_path());
}

TEST(Video, EncoderFailureCarriesItsMessage) {
  SKIP_WITHOUT_FFMPEG();
  const fs::path file = fs::temp_directory_path() / "ctcr_no_such_dir" / "sub" / "trial.mp4";
  fs::remove_all(file.parent_path().parent_path());
  try {
    VideoWriter v(file.string(), 64, 48);
    for (int f = 0; f < kFrames; ++f) v.Add(SolidFrame(64, 48, f));
    v.Close();
    FAIL() << "no error for an output folder that does not exist";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find("ffmpeg"), std::string::npos) << what;
  }
}

TEST(Video, DatasetWriterEncodesItsFrames) {
  const fs::path dir = FreshDir("ctcr_test_video_dataset");
  DatasetWriter writer((dir / "frames").string());
  EXPECT_FALSE(writer.WriteVideo(30.0)) << "no frames, no video";
  constexpr int kW = 32, kH = 24;
  DatasetFrameInfo info;
  info.intrinsics = {kW, kH, 30.0, 30.0, 15.5, 11.5};
  for (int f = 0; f < kFrames; ++f) writer.Add(SolidFrame(kW, kH, f), info);
  VideoOptions missing;
  missing.program = "ctcr-no-such-ffmpeg";
  EXPECT_EQ(writer.WriteVideo(missing), "") << "without ffmpeg the PNGs stay the record";
  EXPECT_FALSE(fs::exists(dir / "frames" / "video.mp4"));
  SKIP_WITHOUT_FFMPEG();
  ASSERT_TRUE(writer.WriteVideo(30.0));
  const fs::path file = dir / "frames" / "video.mp4";
  const auto p = Probe(file);
  EXPECT_EQ(p.count("nb_read_frames") ? p.at("nb_read_frames") : "", std::to_string(kFrames));
  EXPECT_EQ(p.count("width") ? p.at("width") : "", std::to_string(kW));
  EXPECT_EQ(p.count("r_frame_rate") ? p.at("r_frame_rate") : "", "30/1");
  ExpectFrameColours(file, kW, kH, kFrames);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctcr::engine::render
