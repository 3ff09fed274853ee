#pragma once
// The trial loop's renderer thread (internal to the trial loop).

#include <functional>
#include <future>
#include <memory>

#include "engine/render/renderer.h"
#include "experiments/job_thread.h"

namespace ctcr::experiments {

/// The renderer on a thread of its own: made, used and destroyed there, as its GL
/// context needs. Jobs run one at a time, in order; the destructor waits for them.
class FrameThread {
 public:
  explicit FrameThread(const engine::render::RenderConfig& config) {
    thread_.Run([&] { renderer_ = std::make_unique<engine::render::Renderer>(config); }).get();
  }
  ~FrameThread() { thread_.Run([this] { renderer_.reset(); }).wait(); }
  FrameThread(const FrameThread&) = delete;
  FrameThread& operator=(const FrameThread&) = delete;
  std::future<void> Run(std::function<void()> job) { return thread_.Run(std::move(job)); }
  /// From a job only.
  engine::render::Renderer& renderer() { return *renderer_; }

 private:
  JobThread thread_;
  std::unique_ptr<engine::render::Renderer> renderer_;
};

}  // namespace ctcr::experiments
