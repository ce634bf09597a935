#pragma once
// Writes the PPM edge timeline as CSV, one row per edge:
//   frame,edge,t_ns,level
// (`level` is the line level after the edge; t_ns is the frame start given to emit() plus the
// edge's offset). Used by `deckhand ppm --emitter file`, the simulator and tests. Formats into
// a fixed buffer with std::to_chars and write(2)s it: no allocation, byte-identical output on
// every architecture. Thread-bound (see ppm_emitter.h).
#include <array>
#include <memory>
#include <string>

#include "drivers/ppm/ppm_emitter.h"
#include "rc/ppm_timeline.h"

namespace deckhand {

class FileEmitter final : public PpmEmitter {
 public:
  // Creates/truncates `path` and writes the header; nullptr with `error` on failure.
  static std::unique_ptr<FileEmitter> open(const std::string& path, const PpmTiming& timing,
                                           std::string* error);
  // Writes to an fd it takes over (a pipe, a memfd).
  FileEmitter(int fd, const PpmTiming& timing) noexcept;
  FileEmitter(const FileEmitter&) = delete;
  FileEmitter& operator=(const FileEmitter&) = delete;
  ~FileEmitter() override;

  int emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept override;
  std::int64_t frame_period_ns() const noexcept override { return timing_.period_ns; }
  const char* name() const noexcept override { return "file"; }
  EmitterStats stats() const noexcept override { return stats_; }

 private:
  int write_all(const char* data, std::size_t len) noexcept;

  int fd_;
  PpmTiming timing_;
  PpmFrameEdges edges_;
  std::array<char, 64 * PpmFrameEdges::kMaxEdges> buffer_{};
  EmitterStats stats_;
};

}  // namespace deckhand
