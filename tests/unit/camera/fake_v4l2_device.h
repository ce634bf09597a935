#pragma once
// A scripted single-planar V4L2 capture device behind the V4l2Io seam, for host tests (the host
// kernel has no V4L2; tests/system/ runs the same driver against vivid in a VM).
//
// It models what the driver relies on, the way videobuf2 behaves: ENUM_FMT/S_FMT/S_PARM,
// controls, REQBUFS/QUERYBUF/mmap/QBUF/DQBUF/STREAMON, poll, sequence numbers that keep counting
// when no buffer is queued (so a starved queue shows as a gap), and unplug: after unplug() every
// call on an open descriptor fails with ENODEV, poll reports POLLERR|POLLHUP, and the node is
// gone (ENOENT) until replug(). Time does not pass: poll() never waits, it reports a timeout
// when no frame is done. The test produces frames with produce().
//
// Nothing allocates after configure(): buffers and queues are fixed arrays, so the driver's
// allocation-free guarantee can be checked with the fake in the loop. Thread-bound to the
// thread that drives the camera (the camera's own thread model).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera/v4l2_io.h"

namespace deckhand::camera::testing {

class FakeV4l2Device final : public V4l2Io {
 public:
  static constexpr std::uint32_t kMaxBuffers = 32;

  struct Config {
    std::string path = "/dev/video7";
    std::string driver = "fake";
    std::string card = "Fake Camera";
    std::uint32_t device_caps = 0;                               // 0: video capture + streaming
    std::vector<std::pair<std::uint32_t, std::string>> formats;  // empty: GREY, YUYV, RGB3, NV12
    // S_FMT grants this size instead of the requested one when non-zero (a fixed-size sensor).
    std::uint32_t fixed_width = 0;
    std::uint32_t fixed_height = 0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sizes;  // ENUM_FRAMESIZES (discrete)
    std::uint32_t row_padding = 0;        // bytesperline = width * bpp + row_padding
    bool timeperframe = true;             // S_PARM supported
    std::uint32_t max_fps = 60;           // S_PARM clamps the rate to this
    bool gain = true;                     // V4L2_CID_GAIN 0..255 with V4L2_CID_AUTOGAIN
    bool exposure = false;                // V4L2_CID_EXPOSURE_ABSOLUTE 1..10000 (+ _AUTO)
    std::uint32_t max_buffers = 8;        // REQBUFS grants at most this many
    std::uint32_t first_sequence = 1000;  // drivers start anywhere
    std::int64_t t0_ns = 5'000'000'000;
    std::int64_t period_ns = 33'333'333;
    bool monotonic_timestamps = true;
  };

  FakeV4l2Device();
  // Set-up only (allocates).
  void configure(Config c);
  const Config& config() const noexcept { return config_; }

  // ---- scripting ----
  // The driver finishes the oldest queued buffer: sequence and timestamp advance, the image is
  // filled with pattern(sequence, byte index). With no buffer queued the frame is lost but the
  // sequence still advances, as in videobuf2 drivers. Returns false when it was lost.
  bool produce(std::uint32_t flags = 0, std::uint32_t bytesused = 0);
  // The next `n` frames are lost inside the "hardware" (sequence jumps by n).
  void skip(std::uint32_t n) noexcept { sequence_ += n; }
  void set_sequence(std::uint32_t s) noexcept { sequence_ = s; }
  void unplug() noexcept;
  void replug() noexcept { plugged_ = true; }
  // The next call of `request` fails with -error (once).
  void fail_next(unsigned long request, int error) noexcept;
  // poll() returns -EINTR once.
  void interrupt_next_poll() noexcept { eintr_ = true; }

  static std::uint8_t pattern(std::uint32_t sequence, std::size_t i) noexcept {
    return static_cast<std::uint8_t>((sequence * 7u + i * 13u) & 0xffu);
  }

  // ---- inspection ----
  int open_count() const noexcept { return open_fd_ >= 0 ? 1 : 0; }
  bool streaming() const noexcept { return streaming_; }
  std::uint32_t queued() const noexcept { return queued_n_; }
  std::uint32_t done() const noexcept { return done_n_; }
  std::uint32_t buffer_count() const noexcept { return count_; }
  const std::uint8_t* mapping(std::uint32_t index) const noexcept { return bufs_[index].addr; }
  std::uint32_t lost_frames() const noexcept { return lost_; }
  std::int32_t control(std::uint32_t id) const noexcept;
  std::uint32_t pixelformat() const noexcept { return fourcc_; }
  std::uint32_t qbuf_calls() const noexcept { return qbuf_calls_; }
  std::uint32_t opens() const noexcept { return opens_; }
  std::uint32_t interval_num() const noexcept { return num_; }
  std::uint32_t interval_den() const noexcept { return den_; }

  // ---- V4l2Io ----
  int resolve_path(const char* path, char* out, std::size_t size) noexcept override;
  int open(const char* path, int flags) noexcept override;
  int close(int fd) noexcept override;
  int ioctl(int fd, unsigned long request, void* arg) noexcept override;
  int map_fixed(void* addr, std::size_t length, int fd, off_t offset) noexcept override;
  int poll(int fd, short events, int timeout_ms, short* revents) noexcept override;

 private:
  enum class BufState : std::uint8_t { kUser, kQueued, kDone };
  struct Buf {
    BufState state = BufState::kUser;
    std::uint8_t* addr = nullptr;
    std::uint32_t sequence = 0;
    std::uint32_t flags = 0;
    std::uint32_t bytesused = 0;
    std::int64_t t_ns = 0;
  };
  struct Ctrl {
    std::uint32_t id = 0;
    const char* name = "";
    std::int32_t min = 0, max = 0, value = 0;
    bool present = false;
  };
  int do_ioctl(unsigned long request, void* arg) noexcept;
  void free_buffers() noexcept;
  Ctrl* find_ctrl(std::uint32_t id) noexcept;
  std::size_t bpp() const noexcept;

  Config config_;
  bool plugged_ = true;
  int open_fd_ = -1;
  int next_fd_ = 100;
  std::uint32_t opens_ = 0;
  bool dead_fd_ = false;  // the open descriptor belongs to an unplugged device
  std::uint32_t fourcc_ = 0;
  std::uint32_t width_ = 640, height_ = 480;
  std::uint32_t num_ = 1, den_ = 30;
  std::uint32_t count_ = 0;
  std::uint32_t length_ = 0;
  bool streaming_ = false;
  std::array<Buf, kMaxBuffers> bufs_{};
  std::array<std::uint32_t, kMaxBuffers> queue_{};  // FIFO of queued indices
  std::uint32_t queue_head_ = 0, queued_n_ = 0;
  std::array<std::uint32_t, kMaxBuffers> done_q_{};
  std::uint32_t done_head_ = 0, done_n_ = 0;
  std::uint32_t sequence_ = 0;
  std::uint32_t lost_ = 0;
  std::uint32_t qbuf_calls_ = 0;
  std::array<Ctrl, 4> ctrls_{};
  unsigned long fail_request_ = 0;
  int fail_error_ = 0;
  bool eintr_ = false;
};

}  // namespace deckhand::camera::testing
