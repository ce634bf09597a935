#pragma once
// The pipeline's stages in companion mode (docs/autopilot.md), over one AutopilotLink:
//   MavlinkImuSource  dh-imu runs the link: its poll() is the link's poll (read, decode, send),
//                     and the autopilot's IMU samples (with its attitude) come out of it;
//   SightingTap       dh-vision hands each pose's target vector to the link (LANDING_TARGET);
//   NoTrainerSink     dh-ppm sends nothing: the autopilot flies, the trainer port stays idle.
// Thread model as pipeline/stages.h: each is thread-bound to the pipeline thread that calls it.
#include <span>

#include "companion/autopilot_link.h"
#include "pipeline/pipeline.h"
#include "telemetry/landing_target.h"

namespace deckhand::companion {

class MavlinkImuSource final : public pipeline::ImuSource {
 public:
  explicit MavlinkImuSource(AutopilotLink& link) : link_(link) {}
  std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept override {
    return link_.poll(out, timeout_ms);
  }
  const char* name() const noexcept override { return "mavlink"; }

 private:
  AutopilotLink& link_;
};

class SightingTap final : public pipeline::PoseTap {
 public:
  explicit SightingTap(AutopilotLink& link) : link_(link) {}
  void on_pose(const VisionMeasurement& m) noexcept override {
    Sighting s;
    s.t_capture_ns = m.t_capture_ns;
    s.t_B = telemetry::target_in_body(m.target_from_body);
    (void)link_.offer_sighting(s);
  }

 private:
  AutopilotLink& link_;
};

class NoTrainerSink final : public pipeline::CommandSink {
 public:
  void emit(const pipeline::TimedCommand& /*command*/, std::int64_t /*frame_start_ns*/,
            std::int64_t /*now_ns*/) noexcept override {}
  std::int64_t frame_period_ns() const noexcept override { return 20'000'000; }
  const char* name() const noexcept override { return "companion (no PPM)"; }
};

}  // namespace deckhand::companion
