// RunTrial and WriteDataset: the closed loop (trial_loop.h) with the frames it
// saves, as PNGs and a video, or as a labelled dataset.
#include <exception>
#include <memory>

#include "engine/render/dataset_writer.h"
#include "experiments/run_trial.h"
#include "experiments/trial_loop.h"

namespace ctcr::experiments {

namespace {

std::array<double, 6> JointArray(const robot::Joints& q) {
  std::array<double, 6> a{};
  for (int i = 0; i < 6; ++i) a[i] = q[i];
  return a;
}

/// Calibration and joints beside a saved frame.
engine::render::DatasetFrameInfo FrameInfo(const engine::World& w) {
  engine::render::DatasetFrameInfo info;
  info.stamp_s = w.time_s();
  info.intrinsics = w.camera().intrinsics;
  info.X_W_camera = w.camera().X_W_camera;
  info.X_B_camera = w.X_B_camera();
  info.joints = JointArray(w.joints());
  return info;
}

}  // namespace

TrialRecord RunTrial(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress) {
  LoopHooks hooks;
  std::unique_ptr<engine::render::DatasetWriter> writer;
  if (config.save_frames && !config.frames_dir.empty()) {
    writer = std::make_unique<engine::render::DatasetWriter>(config.frames_dir);
    hooks.labels = true;
    hooks.on_frame = [&](const engine::render::RenderOutput& out, const engine::World& w) {
      writer->Add(out, FrameInfo(w));
    };
  }
  TrialRecord rec = RunLoop(config, spec, progress, hooks);
  if (writer) {
    writer->Flush();
    // The PNGs are the record and the video a convenience: a missing ffmpeg or
    // a failed encode is noted in the reason, never a lost trial.
    try {
      if (!writer->WriteVideo(config.world.camera_rate_hz))
        rec.reason += "; no video (ffmpeg not on PATH or no frame), frames kept as PNGs";
    } catch (const std::exception& e) {
      rec.reason += std::string("; video failed: ") + e.what();
    }
  }
  return rec;
}

DatasetResult WriteDataset(const TrialConfig& config, const TrialSpec& spec,
                           const DatasetRequest& request, const ProgressFn& progress) {
  DatasetResult result;
  engine::render::DatasetWriter writer(request.out_dir);
  const double period = request.frame_rate_hz > 0 ? 1.0 / request.frame_rate_hz : 0.0;
  double next_t = 0.0;
  LoopHooks hooks;
  hooks.labels = true;
  hooks.on_frame = [&](const engine::render::RenderOutput& out, const engine::World& w) {
    if (w.time_s() + 1e-9 < next_t) return;
    next_t += period;
    writer.Add(out, FrameInfo(w));
  };
  const TrialRecord rec = RunLoop(config, spec, progress, hooks);
  writer.Flush();
  result.status = rec.status == "failed" ? "failed" : "finished";
  result.reason = rec.reason;
  result.frames = writer.frame_count();
  return result;
}

}  // namespace ctcr::experiments
