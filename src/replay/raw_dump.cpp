#include "replay/raw_dump.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace deckhand::replay {

RawDumpReader::RawDumpReader(std::string path, std::size_t frame_bytes)
    : path_(std::move(path)), frame_bytes_(frame_bytes) {
  if (frame_bytes_ == 0) {
    error_ = InputError{path_, 0, -1, "frame size is zero"};
    return;
  }
  file_ = std::fopen(path_.c_str(), "rb");
  if (file_ == nullptr) {
    error_ = InputError{path_, 0, -1, std::string("cannot open: ") + std::strerror(errno)};
    return;
  }
  struct stat st {};
  if (fstat(fileno(file_), &st) != 0 || !S_ISREG(st.st_mode)) {
    error_ = InputError{path_, 0, -1, "not a regular file"};
    return;
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  frames_ = size / frame_bytes_;
  const std::uint64_t rest = size % frame_bytes_;
  if (size == 0) {
    error_ = InputError{path_, 0, -1, "empty dump (no frames)"};
  } else if (rest != 0) {
    trailing_ = rest;
    partial_tail_ = true;
    error_ = InputError{path_, 0, static_cast<std::int64_t>(frames_ * frame_bytes_),
                        "truncated frame " + std::to_string(frames_) + ": " + std::to_string(rest) +
                            " of " + std::to_string(frame_bytes_) +
                            " bytes (wrong --size or --pixel-format, or a cut-off dump?)"};
  }
}

RawDumpReader::~RawDumpReader() {
  if (file_ != nullptr) {
    std::fclose(file_);
  }
}

bool RawDumpReader::rewind() {
  if (file_ == nullptr) {
    return false;
  }
  if (std::fseek(file_, 0, SEEK_SET) != 0) {
    error_ = InputError{path_, 0, 0, std::string("seek failed: ") + std::strerror(errno)};
    partial_tail_ = false;
    return false;
  }
  read_ = 0;
  return true;
}

bool RawDumpReader::next(std::span<std::uint8_t> out) {
  if (file_ == nullptr || read_ >= frames_ || out.size() < frame_bytes_) {
    return false;
  }
  const std::size_t n = std::fread(out.data(), 1, frame_bytes_, file_);
  if (n != frame_bytes_) {
    error_ = InputError{path_, 0, static_cast<std::int64_t>(read_ * frame_bytes_ + n),
                        std::string("read error: ") + std::strerror(errno)};
    frames_ = read_;
    partial_tail_ = false;
    return false;
  }
  ++read_;
  return true;
}

}  // namespace deckhand::replay
