#include "fake_v4l2_device.h"

#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace deckhand::camera::testing {
namespace {

constexpr std::uint32_t kOffsetStep = 1u << 20;  // buffer i lives at mmap offset i MiB

template <std::size_t N>
void put(std::uint8_t (&to)[N], const std::string& s) {
  std::memset(to, 0, N);
  std::memcpy(to, s.data(), std::min(N - 1, s.size()));
}

}  // namespace

FakeV4l2Device::FakeV4l2Device() {
  configure(Config());
}

void FakeV4l2Device::configure(Config c) {
  if (c.device_caps == 0) {
    c.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  }
  if (c.formats.empty()) {
    c.formats = {{V4L2_PIX_FMT_GREY, "8-bit Greyscale"},
                 {V4L2_PIX_FMT_YUYV, "YUYV 4:2:2"},
                 {V4L2_PIX_FMT_RGB24, "24-bit RGB 8-8-8"},
                 {V4L2_PIX_FMT_NV12, "Y/UV 4:2:0"}};
  }
  config_ = std::move(c);
  fourcc_ = config_.formats.front().first;
  sequence_ = config_.first_sequence;
  ctrls_ = {};
  if (config_.gain) {
    ctrls_[0] = {V4L2_CID_AUTOGAIN, "Gain, Automatic", 0, 1, 1, true};
    ctrls_[1] = {V4L2_CID_GAIN, "Gain", 0, 255, 100, true};
  }
  if (config_.exposure) {
    ctrls_[2] = {
        V4L2_CID_EXPOSURE_AUTO, "Auto Exposure", 0, 3, V4L2_EXPOSURE_APERTURE_PRIORITY, true};
    ctrls_[3] = {V4L2_CID_EXPOSURE_ABSOLUTE, "Exposure Time, Absolute", 1, 10000, 156, true};
  }
}

std::int32_t FakeV4l2Device::control(std::uint32_t id) const noexcept {
  for (const Ctrl& c : ctrls_) {
    if (c.present && c.id == id) {
      return c.value;
    }
  }
  return -1;
}

FakeV4l2Device::Ctrl* FakeV4l2Device::find_ctrl(std::uint32_t id) noexcept {
  for (Ctrl& c : ctrls_) {
    if (c.present && c.id == id) {
      return &c;
    }
  }
  return nullptr;
}

std::size_t FakeV4l2Device::bpp() const noexcept {
  switch (fourcc_) {
    case V4L2_PIX_FMT_GREY: return 1;
    case V4L2_PIX_FMT_YUYV: return 2;
    case V4L2_PIX_FMT_RGB24: return 3;
    default: return 1;  // NV12 luma plane; enough for a fake
  }
}

void FakeV4l2Device::unplug() noexcept {
  plugged_ = false;
  if (open_fd_ >= 0) {
    dead_fd_ = true;
  }
  streaming_ = false;
}

void FakeV4l2Device::fail_next(unsigned long request, int error) noexcept {
  fail_request_ = request;
  fail_error_ = error;
}

bool FakeV4l2Device::produce(std::uint32_t flags, std::uint32_t bytesused) {
  if (!plugged_ || !streaming_) {
    return false;
  }
  const std::uint32_t seq = sequence_++;
  if (queued_n_ == 0) {
    ++lost_;
    return false;
  }
  const std::uint32_t index = queue_[queue_head_];
  queue_head_ = (queue_head_ + 1) % kMaxBuffers;
  --queued_n_;
  Buf& b = bufs_[index];
  const std::size_t image = bpp() * width_ * height_ + config_.row_padding * height_;
  for (std::size_t i = 0; i < image; ++i) {
    b.addr[i] = pattern(seq, i);
  }
  b.state = BufState::kDone;
  b.sequence = seq;
  b.flags = flags | (config_.monotonic_timestamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
                                                  : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN);
  b.bytesused = bytesused != 0 ? bytesused : static_cast<std::uint32_t>(image);
  b.t_ns =
      config_.t0_ns + static_cast<std::int64_t>(seq - config_.first_sequence) * config_.period_ns;
  done_q_[(done_head_ + done_n_) % kMaxBuffers] = index;
  ++done_n_;
  return true;
}

int FakeV4l2Device::resolve_path(const char* path, char* out, std::size_t size) noexcept {
  if (!plugged_ || config_.path != path) {
    return -ENOENT;
  }
  if (config_.path.size() + 1 > size) {
    return -ENAMETOOLONG;
  }
  std::memcpy(out, config_.path.c_str(), config_.path.size() + 1);
  return 0;
}

int FakeV4l2Device::open(const char* path, int /*flags*/) noexcept {
  if (!plugged_ || config_.path != path) {
    return -ENOENT;
  }
  if (open_fd_ >= 0 && !dead_fd_) {
    return -EBUSY;  // the driver under test never opens twice
  }
  open_fd_ = next_fd_++;
  dead_fd_ = false;
  ++opens_;
  sequence_ = config_.first_sequence;  // a re-plugged device counts from its start again
  return open_fd_;
}

void FakeV4l2Device::free_buffers() noexcept {
  for (Buf& b : bufs_) {
    b = Buf();
  }
  count_ = 0;
  queued_n_ = done_n_ = 0;
  queue_head_ = done_head_ = 0;
  streaming_ = false;
}

int FakeV4l2Device::close(int fd) noexcept {
  if (fd != open_fd_) {
    return -EBADF;
  }
  open_fd_ = -1;
  dead_fd_ = false;
  free_buffers();
  return 0;
}

int FakeV4l2Device::map_fixed(void* addr, std::size_t length, int fd, off_t offset) noexcept {
  if (fd != open_fd_) {
    return -EBADF;
  }
  if (dead_fd_) {
    return -ENODEV;
  }
  const std::uint32_t index = static_cast<std::uint32_t>(offset / kOffsetStep);
  if (offset % kOffsetStep != 0 || index >= count_ || length < length_) {
    return -EINVAL;
  }
  void* p =
      ::mmap(addr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0);
  if (p == MAP_FAILED) {
    return -errno;
  }
  bufs_[index].addr = static_cast<std::uint8_t*>(p);
  return 0;
}

int FakeV4l2Device::poll(int fd, short /*events*/, int /*timeout_ms*/, short* revents) noexcept {
  *revents = 0;
  if (fd != open_fd_) {
    *revents = POLLNVAL;
    return 1;
  }
  if (eintr_) {
    eintr_ = false;
    return -EINTR;
  }
  if (dead_fd_) {
    *revents = POLLERR | POLLHUP | POLLPRI;
    return 1;
  }
  if (done_n_ > 0) {
    *revents = POLLIN | POLLRDNORM;
    return 1;
  }
  return 0;
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* arg) noexcept {
  if (fd != open_fd_) {
    return -EBADF;
  }
  if (dead_fd_) {
    return -ENODEV;
  }
  if (fail_request_ == request && fail_error_ != 0) {
    const int e = fail_error_;
    fail_request_ = 0;
    fail_error_ = 0;
    return -e;
  }
  return do_ioctl(request, arg);
}

int FakeV4l2Device::do_ioctl(unsigned long request, void* arg) noexcept {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      put(c->driver, config_.driver);
      put(c->card, config_.card);
      put(c->bus_info, "platform:fake-0");
      c->device_caps = config_.device_caps;
      c->capabilities = config_.device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d->index >= config_.formats.size()) {
        return -EINVAL;
      }
      d->pixelformat = config_.formats[d->index].first;
      put(d->description, config_.formats[d->index].second);
      return 0;
    }
    case VIDIOC_S_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
        return -EINVAL;
      }
      if (streaming_ || count_ != 0) {
        return -EBUSY;
      }
      bool offered = false;
      for (const auto& [code, name] : config_.formats) {
        offered = offered || code == f->fmt.pix.pixelformat;
      }
      // Like real drivers: an unknown format is replaced by the default, not refused.
      fourcc_ = offered ? f->fmt.pix.pixelformat : config_.formats.front().first;
      width_ = config_.fixed_width != 0 ? config_.fixed_width : f->fmt.pix.width;
      height_ = config_.fixed_height != 0 ? config_.fixed_height : f->fmt.pix.height;
      f->fmt.pix.pixelformat = fourcc_;
      f->fmt.pix.width = width_;
      f->fmt.pix.height = height_;
      f->fmt.pix.field = V4L2_FIELD_NONE;
      f->fmt.pix.bytesperline = static_cast<std::uint32_t>(bpp() * width_) + config_.row_padding;
      f->fmt.pix.sizeimage = f->fmt.pix.bytesperline * height_;
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* s = static_cast<v4l2_frmsizeenum*>(arg);
      if (s->index >= config_.sizes.size()) {
        return -EINVAL;
      }
      s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      s->discrete.width = config_.sizes[s->index].first;
      s->discrete.height = config_.sizes[s->index].second;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      if (!config_.timeperframe) {
        return -ENOTTY;
      }
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (request == VIDIOC_S_PARM && p->parm.capture.timeperframe.numerator != 0 &&
          p->parm.capture.timeperframe.denominator != 0) {
        num_ = p->parm.capture.timeperframe.numerator;
        den_ = p->parm.capture.timeperframe.denominator;
        if (den_ > config_.max_fps * num_) {  // faster than the sensor can go
          num_ = 1;
          den_ = config_.max_fps;
        }
      }
      p->parm.capture = {};
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe.numerator = num_;
      p->parm.capture.timeperframe.denominator = den_;
      return 0;
    }
    case VIDIOC_QUERYCTRL: {
      auto* q = static_cast<v4l2_queryctrl*>(arg);
      const bool next = (q->id & V4L2_CTRL_FLAG_NEXT_CTRL) != 0;
      const std::uint32_t id = q->id & ~V4L2_CTRL_FLAG_NEXT_CTRL;
      const Ctrl* found = nullptr;
      for (const Ctrl& c : ctrls_) {
        if (!c.present) {
          continue;
        }
        if (next ? (c.id > id && (found == nullptr || c.id < found->id)) : c.id == id) {
          found = &c;
        }
      }
      if (found == nullptr) {
        return -EINVAL;
      }
      *q = {};
      q->id = found->id;
      q->type = V4L2_CTRL_TYPE_INTEGER;
      put(q->name, found->name);
      q->minimum = found->min;
      q->maximum = found->max;
      q->step = 1;
      return 0;
    }
    case VIDIOC_S_CTRL:
    case VIDIOC_G_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      Ctrl* k = find_ctrl(c->id);
      if (k == nullptr) {
        return -EINVAL;
      }
      if (request == VIDIOC_G_CTRL) {
        c->value = k->value;
        return 0;
      }
      if (c->value < k->min || c->value > k->max) {
        return -ERANGE;
      }
      k->value = c->value;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->memory != V4L2_MEMORY_MMAP || r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
        return -EINVAL;
      }
      if (streaming_) {
        return -EBUSY;
      }
      free_buffers();
      count_ = std::min({r->count, config_.max_buffers, kMaxBuffers});
      length_ = static_cast<std::uint32_t>(bpp() * width_ + config_.row_padding) * height_;
      r->count = count_;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= count_) {
        return -EINVAL;
      }
      b->length = length_;
      b->m.offset = b->index * kOffsetStep;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      ++qbuf_calls_;
      if (b->index >= count_ || bufs_[b->index].state != BufState::kUser ||
          bufs_[b->index].addr == nullptr) {
        return -EINVAL;
      }
      bufs_[b->index].state = BufState::kQueued;
      queue_[(queue_head_ + queued_n_) % kMaxBuffers] = b->index;
      ++queued_n_;
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!streaming_) {
        return -EINVAL;
      }
      if (done_n_ == 0) {
        return -EAGAIN;
      }
      const std::uint32_t index = done_q_[done_head_];
      done_head_ = (done_head_ + 1) % kMaxBuffers;
      --done_n_;
      Buf& buf = bufs_[index];
      buf.state = BufState::kUser;
      b->index = index;
      b->sequence = buf.sequence;
      b->flags = buf.flags;
      b->bytesused = buf.bytesused;
      b->length = length_;
      b->timestamp.tv_sec = static_cast<decltype(b->timestamp.tv_sec)>(buf.t_ns / 1'000'000'000);
      b->timestamp.tv_usec =
          static_cast<decltype(b->timestamp.tv_usec)>(buf.t_ns % 1'000'000'000 / 1000);
      return 0;
    }
    case VIDIOC_STREAMON:
      if (count_ == 0) {
        return -EINVAL;
      }
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      for (std::uint32_t i = 0; i < count_; ++i) {
        bufs_[i].state = BufState::kUser;
      }
      queued_n_ = done_n_ = 0;
      queue_head_ = done_head_ = 0;
      return 0;
    case VIDIOC_ENUMINPUT: {
      auto* in = static_cast<v4l2_input*>(arg);
      if (in->index != 0) {
        return -EINVAL;
      }
      put(in->name, "Camera 0");
      in->type = V4L2_INPUT_TYPE_CAMERA;
      return 0;
    }
    case VIDIOC_G_INPUT: *static_cast<int*>(arg) = 0; return 0;
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* iv = static_cast<v4l2_frmivalenum*>(arg);
      if (iv->index > 1) {
        return -EINVAL;
      }
      iv->type = V4L2_FRMIVAL_TYPE_DISCRETE;
      iv->discrete = {1, iv->index == 0 ? 30u : 15u};
      return 0;
    }
    default: return -ENOTTY;
  }
}

}  // namespace deckhand::camera::testing
