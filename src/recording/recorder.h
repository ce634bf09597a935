#pragma once
// Records camera frames and IMU samples to disk in the replay format (SPEC §5), without ever
// holding up the threads that produce them.
//
//   DIR/NAME            frames back to back (what `deckhand replay` reads)
//   DIR/NAME.ts.csv     frame,t_ns            (sequence number and capture time per frame)
//   DIR/NAME.imu.csv    t_ns,gx,gy,gz,ax,ay,az (body FRD, rad/s, m/s² specific force)
//   DIR/NAME.config.toml  a copy of the configuration the recording was made with
//
// Producers (the capture thread for frames, the IMU thread for samples; one thread each) hand
// items over through bounded lock-free SPSC rings: no allocation, no lock, no system call. A
// full ring drops the item and counts it (stats(); the writer thread also logs each new drop
// once a second), so a slow disk costs recorded frames, never a late control loop.
//
// Frames go in either by FrameRef (zero copy: the ring holds the reference, so the buffer
// returns to its pool only once written — size the pool for it) or by ImageView (copied into
// one of the recorder's own buffers allocated at start-up; the caller's buffer is free at once).
//
// A writer thread (normal priority; it may block on the disk) drains the rings and calls
// fdatasync on all files every `sync_interval_ms`. On power loss at most the last sync
// interval plus what was queued is lost: sync_interval_ms of frames and IMU, plus up to
// kFrameQueue frames and kImuQueue samples in memory (defaults: 250 ms + 16 frames).
//
// Thread model: construct/stop on a set-up thread; push_frame* from one producer thread,
// push_imu from one (possibly other) producer thread; stats() from any thread.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "core/frame_pool.h"
#include "core/image.h"

namespace deckhand::recording {

struct RecorderSettings {
  std::string out_dir;               // created if missing
  std::string name = "capture.raw";  // the dump's file name in out_dir
  PixelFormat format = PixelFormat::kGrey;
  int width = 0, height = 0;   // every frame must have this size and format
  int copy_buffers = 8;        // for push_frame(ImageView); ≤ kFrameQueue
  int sync_interval_ms = 250;  // fdatasync period (bounds the loss on power cut)
  std::string config_text;     // written to NAME.config.toml (may be empty)
};

struct RecorderImuSample {
  std::int64_t t_ns = 0;
  double gyro_rad_s[3] = {0, 0, 0};
  double accel_m_s2[3] = {0, 0, 0};
};

struct RecorderStats {
  std::uint64_t frames_written = 0;
  std::uint64_t frames_dropped = 0;   // ring full or no copy buffer free
  std::uint64_t frames_rejected = 0;  // wrong size/format, or the writer failed
  std::uint64_t imu_written = 0;
  std::uint64_t imu_dropped = 0;
  std::uint64_t syncs = 0;
  std::uint64_t bytes_written = 0;
};

class Recorder {
 public:
  static constexpr std::size_t kFrameQueue = 16;
  static constexpr std::size_t kImuQueue = 4096;  // 4 s at 1 kHz

  // Opens the files and starts the writer; throws std::runtime_error naming the file.
  explicit Recorder(RecorderSettings settings);
  ~Recorder();  // stop()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // ---- producer threads: never allocate, lock or block ----
  bool push_frame(const FrameRef& frame) noexcept;
  bool push_frame(const ImageView& image, std::uint64_t sequence, std::int64_t t_ns) noexcept;
  bool push_imu(const RecorderImuSample& sample) noexcept;

  // Drains what is queued, syncs and closes. Idempotent.
  void stop();
  RecorderStats stats() const noexcept;
  // The first write error (file and reason), once the writer has hit one.
  std::optional<std::string> error() const;
  const std::string& dump_path() const noexcept { return dump_path_; }

 private:
  struct Impl;
  void writer_loop();
  std::string dump_path_;
  std::unique_ptr<Impl> impl_;
  std::thread writer_;
};

}  // namespace deckhand::recording
