#pragma once
// Value types of the camera drivers: what is asked for, what the device granted, how a call
// failed, what happened on one capture step, and running counters. All reentrant value types.
#include <cstdint>
#include <string>

#include "core/clock.h"
#include "core/frame_pool.h"
#include "core/image.h"

namespace deckhand::camera {

// A V4L2 fourcc built from its four characters (V4L2's v4l2_fourcc()).
constexpr std::uint32_t fourcc(char a, char b, char c, char d) noexcept {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(d)) << 24;
}

struct CaptureSettings {
  // A device node or a stable link to one (/dev/v4l/by-id/..., /dev/v4l/by-path/...). The link
  // is resolved again on every reconnect, since a replugged camera may get another node.
  std::string device = "/dev/video0";
  // Requested pixel format as a fourcc: anything but GREY, YUYV or RGB3 (RGB24) is refused,
  // with the device's own list in the message.
  std::uint32_t fourcc = 0;
  int width_px = 640;
  int height_px = 480;
  double fps = 30.0;  // VIDIOC_S_PARM; 0 leaves the device's frame interval alone
  int buffers = 4;    // mmap buffers asked for (the driver may grant more or fewer)
  // Manual exposure in µs (V4L2_CID_EXPOSURE_ABSOLUTE, 100 µs units); 0 leaves it alone.
  std::int32_t exposure_us = 0;
  std::int32_t gain = -1;  // V4L2_CID_GAIN, driver units, auto gain off; < 0 leaves it alone
  std::int64_t stall_timeout_ns = 200 * kNsPerMs;  // no frame for this long: "stalled"
  std::int64_t reconnect_min_ns = 100 * kNsPerMs;  // after an unplug, first retry ...
  std::int64_t reconnect_max_ns = 2 * kNsPerS;     // ... doubling up to this
};

struct GrantedFormat {
  std::string requested_device;  // as configured
  std::string device_path;       // the node actually opened (links resolved)
  std::string driver;            // v4l2_capability: driver, card, bus_info
  std::string card;
  std::string bus_info;
  PixelFormat format = PixelFormat::kGrey;
  int width_px = 0;
  int height_px = 0;
  std::size_t stride_bytes = 0;
  std::size_t image_bytes = 0;
  double fps = 0.0;           // granted frame rate; 0 when the device reports none
  bool fps_settable = false;  // the device honours VIDIOC_S_PARM
  int buffers = 0;
  std::int32_t exposure_us = 0;  // read back after setting; 0 when left alone
  std::int32_t gain = -1;        // read back after setting; -1 when left alone
};

// One line for logs and the `deckhand camera` commands.
std::string describe(const GrantedFormat& g);

enum class CameraErrc : std::uint8_t {
  kOk,
  kOpen,        // open(2) failed (no such node, permission)
  kNotCapture,  // not a single-planar video capture device with streaming I/O
  kFormat,      // requested pixel format refused (not supported by deckhand or device)
  kSize,        // the device would not give the requested size
  kFrameRate,   // S_PARM/G_PARM failed in a way that is not "unsupported"
  kControl,     // exposure/gain control missing or out of range
  kBuffers,     // REQBUFS/QUERYBUF/QBUF failed or buffers too small/large
  kMap,         // mmap of a buffer failed
  kStream,      // STREAMON failed
  kNoDevice,    // the device went away (ENODEV) during set-up
  kState,       // call not valid in this state (e.g. next() before start())
};

const char* errc_name(CameraErrc c) noexcept;

// Result of a set-up call: ok(), or a code, the errno involved (0 if none) and a message that
// names the device and what it offers.
struct CameraStatus {
  CameraErrc code = CameraErrc::kOk;
  int error_number = 0;
  std::string message;

  bool ok() const noexcept { return code == CameraErrc::kOk; }
  static CameraStatus success() { return {}; }
};

enum class CaptureEventKind : std::uint8_t {
  kFrame,         // `frame` holds a buffer; `dropped` frames were lost just before it
  kFrameError,    // the driver flagged a buffer as corrupt (V4L2_BUF_FLAG_ERROR) or short
  kOverrun,       // a frame was re-queued unseen: the pipeline holds every other buffer
  kStalled,       // no frame within the stall timeout (repeats while it lasts)
  kDisconnected,  // the device went away (once per unplug); capture retries with back-off
  kReconnecting,  // still gone; `attempts` so far, `error_number` of the last one
  kReconnected,   // streaming again after `attempts` attempts
};

const char* event_name(CaptureEventKind k) noexcept;

struct CaptureEvent {
  CaptureEventKind kind = CaptureEventKind::kStalled;
  FrameRef frame;
  std::uint64_t dropped = 0;
  int error_number = 0;
  std::uint32_t attempts = 0;
};

// Running counters. Thread-bound to the capture thread; copy them out to publish.
struct CaptureStats {
  std::uint64_t frames = 0;        // frames handed to the pipeline
  std::uint64_t dropped = 0;       // frames the sequence numbers say were never delivered
  std::uint64_t overruns = 0;      // frames re-queued because the pipeline held the rest
  std::uint64_t frame_errors = 0;  // V4L2_BUF_FLAG_ERROR buffers
  std::uint64_t short_frames = 0;  // bytesused smaller than one image
  std::uint64_t stalls = 0;        // stall timeouts (each one, not episodes)
  std::uint64_t disconnects = 0;   // unplugs seen
  std::uint64_t reconnects = 0;    // successful reconnects
  std::uint64_t reconnect_failures = 0;
  std::uint64_t sequence_resets = 0;        // the driver's count went backwards mid-stream
  std::uint64_t timestamp_fallbacks = 0;    // buffers without a monotonic driver timestamp
  std::uint64_t timestamp_regressions = 0;  // timestamps not after the previous frame's
};

}  // namespace deckhand::camera
