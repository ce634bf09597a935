#include "recording/taps.h"

namespace deckhand::recording {

pipeline::SourcePoll RecordingFrameSource::next(FrameRef& out, int timeout_ms) noexcept {
  const pipeline::SourcePoll r = inner_->next(out, timeout_ms);
  if (r == pipeline::SourcePoll::kFrame) {
    // The copy path: the camera's buffer must go back to the driver as soon as vision is done
    // with it, whatever the disk does.
    const FrameInfo& info = out.info();
    (void)recorder_.push_frame(out.view(), info.sequence, info.t_capture_ns);
  }
  return r;
}

std::size_t RecordingImuSource::poll(std::span<est::ImuSample> out, int timeout_ms) noexcept {
  const std::size_t n = inner_->poll(out, timeout_ms);
  for (std::size_t i = 0; i < n; ++i) {
    RecorderImuSample s;
    s.t_ns = out[i].t_ns;
    for (int k = 0; k < 3; ++k) {
      s.gyro_rad_s[k] = out[i].gyro_rad_s[k];
      s.accel_m_s2[k] = out[i].accel_m_s2[k];
    }
    (void)recorder_.push_imu(s);
  }
  return n;
}

}  // namespace deckhand::recording
