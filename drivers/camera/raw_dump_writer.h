#pragma once
// Writes frames as a SPEC §5 raw dump: packed rows (no driver row padding), frames back to back,
// exactly the layout `v4l2-ctl --stream-mmap --stream-to=FILE` produces for unpadded formats,
// plus FILE.ts.csv ("frame,t_ns": the frame's position in the dump and its capture time).
// For tools (`deckhand camera capture`, `deckhand-libcamera capture`): it blocks on the file
// system, so the flight pipeline records through its own bounded queue instead.
// Thread-bound; throws std::runtime_error naming the file when a write fails.
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/frame_pool.h"

namespace deckhand::camera {

class RawDumpWriter {
 public:
  explicit RawDumpWriter(const std::string& path);
  RawDumpWriter(const RawDumpWriter&) = delete;
  RawDumpWriter& operator=(const RawDumpWriter&) = delete;
  ~RawDumpWriter() { (void)close(); }

  void write(const FrameRef& frame);
  // False when flushing failed (disk full): the dump is incomplete.
  [[nodiscard]] bool close();
  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  std::string path_;
  std::FILE* frames_ = nullptr;
  std::FILE* ts_ = nullptr;
  std::uint64_t count_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace deckhand::camera
