#pragma once
// A raw frame dump (SPEC §5): frames back to back, no header, exactly what
// `v4l2-ctl --stream-mmap --stream-to=FILE` writes. The frame size comes from the camera file
// or the command line. A trailing partial frame is reported with its byte offset after the
// complete frames have been read.
//
// Thread-bound to the replay thread; owns its file descriptor (not copyable).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>

#include "replay/input_error.h"

namespace deckhand::replay {

class RawDumpReader {
 public:
  // Opens the dump; on failure error() says why and frame_count() is 0.
  RawDumpReader(std::string path, std::size_t frame_bytes);
  ~RawDumpReader();
  RawDumpReader(const RawDumpReader&) = delete;
  RawDumpReader& operator=(const RawDumpReader&) = delete;

  const std::string& path() const noexcept { return path_; }
  std::uint64_t frame_count() const noexcept { return frames_; }
  std::size_t frame_bytes() const noexcept { return frame_bytes_; }
  // Open failure, empty file, or the trailing partial frame (offset of its first byte).
  const std::optional<InputError>& error() const noexcept { return error_; }
  // Bytes after the last complete frame (a cut-off capture); 0 for a whole dump.
  std::uint64_t trailing_bytes() const noexcept { return trailing_; }
  // True when error() is only the trailing partial frame (the whole frames are all readable).
  bool only_partial_tail() const noexcept { return partial_tail_ && error_ && frames_ > 0; }
  // Back to the first frame (--loop); false on a seek error (then error() is set).
  bool rewind();
  // Reads the next complete frame into `out` (frame_bytes long). False at the end or on a read
  // error (then error() is set).
  bool next(std::span<std::uint8_t> out);

 private:
  std::string path_;
  std::size_t frame_bytes_;
  std::FILE* file_ = nullptr;
  std::uint64_t frames_ = 0;
  std::uint64_t read_ = 0;
  std::uint64_t trailing_ = 0;
  bool partial_tail_ = false;
  std::optional<InputError> error_;
};

}  // namespace deckhand::replay
