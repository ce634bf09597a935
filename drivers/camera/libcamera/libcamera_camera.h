#pragma once
// Capture through libcamera (for cameras that need an ISP pipeline V4L2 alone cannot drive,
// such as Raspberry Pi CSI sensors). Same events, settings and FramePool lending as V4l2Camera,
// so the pipeline code does not care which backend fills its frames.
//
// Lives in the dynamically linked `deckhand-libcamera` program only: libcamera loads its IPA
// modules with dlopen at run time, which a static binary cannot do, so the static deckhand
// flavours use drivers/camera/v4l2_camera.h. Differences from V4l2Camera, by design of
// libcamera 0.0.3: it allocates inside queueRequest() and its signal delivery (not real-time
// safe), and it does not reconnect after an unplug (it reports kDisconnected and stays so).
//
// Thread model: thread-bound to the thread that calls start()/next()/stop(); libcamera's own
// thread only pushes completed requests into a lock-free ring and wakes us through an eventfd.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/frame_pool.h"
#include "core/spsc_ring.h"
#include "drivers/camera/capture_types.h"
#include "drivers/camera/sequence_tracker.h"

namespace libcamera {
class Camera;
class CameraConfiguration;
class CameraManager;
class FrameBufferAllocator;
class Request;
class Stream;
}  // namespace libcamera

namespace deckhand::camera {

class LibcameraCamera {
 public:
  LibcameraCamera();
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;
  ~LibcameraCamera();

  // Starts libcamera's camera manager (enumerates devices).
  CameraStatus start_manager();
  // Camera ids libcamera found, in its order; empty when there is no camera it supports.
  std::vector<std::string> camera_ids() const;
  // The message for an empty list: names what was looked at.
  static std::string no_cameras_message();
  static std::string libcamera_version();

  // `settings.device` is a libcamera camera id, or empty for the first camera.
  CameraStatus start(const CaptureSettings& settings);
  CaptureEvent next() noexcept;
  void stop() noexcept;

  const GrantedFormat& granted() const noexcept { return granted_; }
  const CaptureStats& stats() const noexcept { return stats_; }
  FramePool* pool() noexcept { return pool_.get(); }

 private:
  void on_request_completed(libcamera::Request* request);  // libcamera's thread
  void on_disconnected();                                  // libcamera's thread
  void release() noexcept;

  std::unique_ptr<libcamera::CameraManager> manager_;
  std::shared_ptr<libcamera::Camera> camera_;
  std::unique_ptr<libcamera::CameraConfiguration> config_;
  std::unique_ptr<libcamera::FrameBufferAllocator> allocator_;
  libcamera::Stream* stream_ = nullptr;
  std::vector<std::unique_ptr<libcamera::Request>> requests_;
  struct Mapping {
    void* address = nullptr;
    std::size_t length = 0;
  };
  std::vector<Mapping> mappings_;
  std::unique_ptr<FramePool> pool_;
  SpscRing<libcamera::Request*, 64> completed_;
  int wake_fd_ = -1;  // eventfd written by libcamera's thread
  std::atomic<bool> disconnected_{false};
  bool reported_disconnect_ = false;
  bool started_ = false;
  bool acquired_ = false;
  SequenceTracker sequence_;
  GrantedFormat granted_;
  CaptureStats stats_;
  CaptureSettings settings_;
  std::int64_t last_timestamp_ns_ = 0;
};

}  // namespace deckhand::camera
