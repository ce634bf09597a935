#pragma once
// `deckhand run --record DIR`: the pipeline's frame and IMU sources wrapped so that everything
// they deliver is also handed to a Recorder. The wrappers run on the source's own thread
// (dh-capture, dh-imu) and only add the Recorder's non-blocking, allocation-free pushes: a
// recording that cannot keep up drops and counts, it never slows the flight path.
// Thread-bound like the sources they wrap; the Recorder must outlive them.
#include <memory>

#include "pipeline/stages.h"
#include "recording/recorder.h"

namespace deckhand::recording {

class RecordingFrameSource final : public pipeline::FrameSource {
 public:
  RecordingFrameSource(std::unique_ptr<pipeline::FrameSource> inner, Recorder& recorder)
      : inner_(std::move(inner)), recorder_(recorder) {}
  pipeline::SourcePoll next(FrameRef& out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return inner_->name(); }
  // Includes the frames still queued in the Recorder until it has stopped.
  std::size_t frames_held() const noexcept override { return inner_->frames_held(); }

 private:
  std::unique_ptr<pipeline::FrameSource> inner_;
  Recorder& recorder_;
};

class RecordingImuSource final : public pipeline::ImuSource {
 public:
  RecordingImuSource(std::unique_ptr<pipeline::ImuSource> inner, Recorder& recorder)
      : inner_(std::move(inner)), recorder_(recorder) {}
  std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return inner_->name(); }

 private:
  std::unique_ptr<pipeline::ImuSource> inner_;
  Recorder& recorder_;
};

}  // namespace deckhand::recording
