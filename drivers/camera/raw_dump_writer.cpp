#include "drivers/camera/raw_dump_writer.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace deckhand::camera {

RawDumpWriter::RawDumpWriter(const std::string& path) : path_(path) {
  frames_ = std::fopen(path.c_str(), "wb");
  ts_ = std::fopen((path + ".ts.csv").c_str(), "w");
  if (frames_ == nullptr || ts_ == nullptr) {
    const int e = errno;
    (void)close();
    throw std::runtime_error("cannot write " + path + " or its .ts.csv: " + std::strerror(e));
  }
  std::fputs("frame,t_ns\n", ts_);
}

void RawDumpWriter::write(const FrameRef& f) {
  const FrameInfo& info = f.info();
  const ImageView v = f.view();
  const std::size_t row = bytes_per_pixel(info.format) * static_cast<std::size_t>(info.width);
  bool ok = true;
  for (int y = 0; y < info.height && ok; ++y) {
    ok = std::fwrite(v.row(y), 1, row, frames_) == row;
  }
  ok = ok && std::fprintf(ts_, "%llu,%lld\n", static_cast<unsigned long long>(count_),
                          static_cast<long long>(info.t_capture_ns)) > 0;
  if (!ok) {
    throw std::runtime_error("writing " + path_ + ": " + std::strerror(errno));
  }
  ++count_;
  bytes_ += row * static_cast<std::size_t>(info.height);
}

bool RawDumpWriter::close() {
  bool ok = true;
  if (frames_ != nullptr) {
    ok = std::fclose(frames_) == 0;
    frames_ = nullptr;
  }
  if (ts_ != nullptr) {
    ok = std::fclose(ts_) == 0 && ok;
    ts_ = nullptr;
  }
  return ok;
}

}  // namespace deckhand::camera
