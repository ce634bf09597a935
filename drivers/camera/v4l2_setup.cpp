// V4l2Camera set-up: open, capability check, format/size/rate/control negotiation, buffer
// mapping, and the start-up error messages. Runs at start() and again, allocation-free, on
// every reconnect attempt (only explain() allocates, and only start() calls it).
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/camera/v4l2_camera.h"

namespace deckhand::camera {
namespace {

std::size_t page_round(std::size_t n) noexcept {
  const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  return (n + page - 1) / page * page;
}

template <std::size_t N>
void copy_text(std::array<char, N>& to, const std::uint8_t* from, std::size_t from_size) noexcept {
  const std::size_t n = std::min(N - 1, from_size);
  std::memcpy(to.data(), from, n);
  to[n] = '\0';
}

// Failure::what markers for controls (compared by address).
constexpr const char* kMissing = "control missing";
constexpr const char* kOutOfRange = "control out of range";

std::string text(const char* s) {
  return std::string(s);
}

std::string errno_text(int e) {
  return std::string(std::strerror(e));
}

}  // namespace

V4l2Camera::Failure V4l2Camera::bring_up() noexcept {
  if (int r = io_.resolve_path(settings_.device.c_str(), path_.data(), path_.size()); r < 0) {
    std::strncpy(path_.data(), settings_.device.c_str(), path_.size() - 1);
    return {CameraErrc::kOpen, -r, "realpath"};
  }
  const int fd = io_.open(path_.data(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return {CameraErrc::kOpen, -fd, "open"};
  }
  fd_ = fd;
  Failure f;
  v4l2_capability cap{};
  if (int r = io_.ioctl(fd_, VIDIOC_QUERYCAP, &cap); r < 0) {
    f = {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kNotCapture, -r, "VIDIOC_QUERYCAP"};
  } else {
    copy_text(detail_.driver, cap.driver, sizeof cap.driver);
    copy_text(detail_.card, cap.card, sizeof cap.card);
    copy_text(detail_.bus_info, cap.bus_info, sizeof cap.bus_info);
    detail_.device_caps =
        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
    const std::uint32_t need = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
    if ((detail_.device_caps & need) != need) {
      f = {CameraErrc::kNotCapture, 0, "VIDIOC_QUERYCAP"};
    }
  }
  if (f.code == CameraErrc::kOk) {
    f = negotiate_format();
  }
  if (f.code == CameraErrc::kOk) {
    f = negotiate_rate();
  }
  if (f.code == CameraErrc::kOk) {
    f = apply_controls();
  }
  if (f.code == CameraErrc::kOk) {
    f = map_and_queue();
  }
  if (f.code == CameraErrc::kOk) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (int r = io_.ioctl(fd_, VIDIOC_STREAMON, &type); r < 0) {
      f = {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kStream, -r, "VIDIOC_STREAMON"};
    } else {
      stream_on_ = true;
    }
  }
  if (f.code != CameraErrc::kOk) {
    release_device();
    return f;
  }
  sequence_.new_session();
  stalled_ = false;
  return f;
}

V4l2Camera::Failure V4l2Camera::negotiate_format() noexcept {
  offer_.count = 0;
  for (std::uint32_t i = 0; i < FormatOffer::kMax; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    const int r = io_.ioctl(fd_, VIDIOC_ENUM_FMT, &d);
    if (r == -ENODEV) {
      return {CameraErrc::kNoDevice, ENODEV, "VIDIOC_ENUM_FMT"};
    }
    if (r < 0) {
      break;  // EINVAL ends the list
    }
    char desc[sizeof d.description + 1];
    std::memcpy(desc, d.description, sizeof d.description);
    desc[sizeof d.description] = '\0';
    offer_.add(d.pixelformat, desc);
  }
  if (!acceptable(offer_, settings_.fourcc)) {
    return {CameraErrc::kFormat, 0, "VIDIOC_ENUM_FMT"};
  }
  const PixelFormat format = *pixel_format_of(settings_.fourcc);
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(settings_.width_px);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(settings_.height_px);
  fmt.fmt.pix.pixelformat = settings_.fourcc;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (int r = io_.ioctl(fd_, VIDIOC_S_FMT, &fmt); r < 0) {
    return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kFormat, -r, "VIDIOC_S_FMT"};
  }
  detail_.granted_fourcc = fmt.fmt.pix.pixelformat;
  detail_.granted_width = fmt.fmt.pix.width;
  detail_.granted_height = fmt.fmt.pix.height;
  if (fmt.fmt.pix.pixelformat != settings_.fourcc) {
    return {CameraErrc::kFormat, 0, "VIDIOC_S_FMT"};
  }
  if (fmt.fmt.pix.width != static_cast<std::uint32_t>(settings_.width_px) ||
      fmt.fmt.pix.height != static_cast<std::uint32_t>(settings_.height_px)) {
    collect_sizes();
    return {CameraErrc::kSize, 0, "VIDIOC_S_FMT"};
  }
  const std::size_t row = bytes_per_pixel(format) * fmt.fmt.pix.width;
  const std::size_t stride = std::max<std::size_t>(fmt.fmt.pix.bytesperline, row);
  const std::size_t image = stride * fmt.fmt.pix.height;
  if (fmt.fmt.pix.sizeimage != 0 && fmt.fmt.pix.sizeimage < image) {
    return {CameraErrc::kSize, 0, "VIDIOC_S_FMT sizeimage"};
  }
  granted_.format = format;
  granted_.width_px = static_cast<int>(fmt.fmt.pix.width);
  granted_.height_px = static_cast<int>(fmt.fmt.pix.height);
  granted_.stride_bytes = stride;
  granted_.image_bytes = image;
  return {};
}

void V4l2Camera::collect_sizes() noexcept {
  detail_.size_count = 0;
  detail_.is_stepwise = false;
  for (std::uint32_t i = 0; i < detail_.sizes.size(); ++i) {
    v4l2_frmsizeenum s{};
    s.index = i;
    s.pixel_format = settings_.fourcc;
    if (io_.ioctl(fd_, VIDIOC_ENUM_FRAMESIZES, &s) < 0) {
      break;
    }
    if (s.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      detail_.sizes[detail_.size_count++] = {s.discrete.width, s.discrete.height};
    } else {
      detail_.is_stepwise = true;
      detail_.stepwise = {s.stepwise.min_width,  s.stepwise.max_width,  s.stepwise.step_width,
                          s.stepwise.min_height, s.stepwise.max_height, s.stepwise.step_height};
      break;
    }
  }
}

V4l2Camera::Failure V4l2Camera::negotiate_rate() noexcept {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const int g = io_.ioctl(fd_, VIDIOC_G_PARM, &parm);
  if (g == -ENODEV) {
    return {CameraErrc::kNoDevice, ENODEV, "VIDIOC_G_PARM"};
  }
  granted_.fps_settable = g >= 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0;
  if (granted_.fps_settable && settings_.fps > 0.0) {
    const FrameInterval want = interval_for_fps(settings_.fps);
    parm = {};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = want.numerator;
    parm.parm.capture.timeperframe.denominator = want.denominator;
    if (int r = io_.ioctl(fd_, VIDIOC_S_PARM, &parm); r < 0) {
      return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kFrameRate, -r, "VIDIOC_S_PARM"};
    }
  }
  const FrameInterval got{g >= 0 ? parm.parm.capture.timeperframe.numerator : 0u,
                          g >= 0 ? parm.parm.capture.timeperframe.denominator : 0u};
  granted_.fps = got.fps();
  return {};
}

V4l2Camera::Failure V4l2Camera::set_control(std::uint32_t id, std::uint32_t auto_id,
                                            std::int32_t auto_manual_value, std::int32_t value,
                                            std::int32_t* granted) noexcept {
  v4l2_queryctrl q{};
  q.id = id;
  if (int r = io_.ioctl(fd_, VIDIOC_QUERYCTRL, &q);
      r < 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED) != 0) {
    if (r == -ENODEV) {
      return {CameraErrc::kNoDevice, ENODEV, "VIDIOC_QUERYCTRL"};
    }
    collect_controls();
    return {CameraErrc::kControl, 0, kMissing};
  }
  if (value < q.minimum || value > q.maximum) {
    detail_.control_min = q.minimum;
    detail_.control_max = q.maximum;
    return {CameraErrc::kControl, ERANGE, kOutOfRange};
  }
  // Switch the automatic mode off first: drivers mark the manual control inactive (and some
  // ignore it) while the automatic one is on.
  v4l2_queryctrl qa{};
  qa.id = auto_id;
  if (io_.ioctl(fd_, VIDIOC_QUERYCTRL, &qa) >= 0 && (qa.flags & V4L2_CTRL_FLAG_DISABLED) == 0) {
    v4l2_control a{auto_id, auto_manual_value};
    if (int r = io_.ioctl(fd_, VIDIOC_S_CTRL, &a); r < 0) {
      return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kControl, -r, "VIDIOC_S_CTRL"};
    }
  }
  v4l2_control c{id, value};
  if (int r = io_.ioctl(fd_, VIDIOC_S_CTRL, &c); r < 0) {
    return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kControl, -r, "VIDIOC_S_CTRL"};
  }
  c.value = 0;
  if (int r = io_.ioctl(fd_, VIDIOC_G_CTRL, &c); r < 0) {
    return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kControl, -r, "VIDIOC_G_CTRL"};
  }
  *granted = c.value;
  return {};
}

void V4l2Camera::collect_controls() noexcept {
  detail_.control_count = 0;
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (detail_.control_count < detail_.controls.size() &&
         io_.ioctl(fd_, VIDIOC_QUERYCTRL, &q) >= 0) {
    if (q.type != V4L2_CTRL_TYPE_CTRL_CLASS && (q.flags & V4L2_CTRL_FLAG_DISABLED) == 0) {
      copy_text(detail_.controls[detail_.control_count++], q.name, sizeof q.name);
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
}

V4l2Camera::Failure V4l2Camera::apply_controls() noexcept {
  granted_.gain = -1;
  granted_.exposure_us = 0;
  if (settings_.gain >= 0) {
    std::int32_t got = 0;
    detail_.control_is_gain = true;
    const Failure f = set_control(V4L2_CID_GAIN, V4L2_CID_AUTOGAIN, 0, settings_.gain, &got);
    if (f.code != CameraErrc::kOk) {
      return f;
    }
    granted_.gain = got;
  }
  if (settings_.exposure_us > 0) {
    // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 µs units.
    const std::int32_t units = std::max<std::int32_t>(1, (settings_.exposure_us + 50) / 100);
    std::int32_t got = 0;
    detail_.control_is_gain = false;
    const Failure f = set_control(V4L2_CID_EXPOSURE_ABSOLUTE, V4L2_CID_EXPOSURE_AUTO,
                                  V4L2_EXPOSURE_MANUAL, units, &got);
    if (f.code != CameraErrc::kOk) {
      return f;
    }
    granted_.exposure_us = got * 100;
  }
  return {};
}

V4l2Camera::Failure V4l2Camera::map_and_queue() noexcept {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(settings_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (int r = io_.ioctl(fd_, VIDIOC_REQBUFS, &req); r < 0) {
    return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kBuffers, -r, "VIDIOC_REQBUFS"};
  }
  if (req.count < 2) {
    return {CameraErrc::kBuffers, ENOMEM, "VIDIOC_REQBUFS count"};
  }
  // The first session decides the geometry of the reservation; later sessions must fit in it.
  const std::uint32_t limit = slot_count_ != 0 ? slot_count_ : kMaxBuffers;
  buffer_count_ = std::min(req.count, limit);
  std::array<v4l2_buffer, kMaxBuffers> bufs{};
  std::size_t longest = 0;
  for (std::uint32_t i = 0; i < buffer_count_; ++i) {
    v4l2_buffer& b = bufs[i];
    b.index = i;
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (int r = io_.ioctl(fd_, VIDIOC_QUERYBUF, &b); r < 0) {
      return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kBuffers, -r, "VIDIOC_QUERYBUF"};
    }
    if (b.length < granted_.image_bytes) {
      return {CameraErrc::kBuffers, 0, "VIDIOC_QUERYBUF length"};
    }
    longest = std::max<std::size_t>(longest, b.length);
  }
  if (reservation_ == nullptr) {
    slot_bytes_ = page_round(longest);
    slot_count_ = buffer_count_;
    reservation_bytes_ = slot_bytes_ * slot_count_;
    void* p = ::mmap(nullptr, reservation_bytes_, PROT_NONE,
                     MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) {
      reservation_ = nullptr;
      slot_count_ = 0;
      return {CameraErrc::kMap, errno, "mmap reservation"};
    }
    reservation_ = static_cast<std::uint8_t*>(p);
    std::vector<std::span<std::uint8_t>> spans;
    for (std::uint32_t i = 0; i < slot_count_; ++i) {
      spans.emplace_back(reservation_ + i * slot_bytes_, slot_bytes_);
    }
    pool_ = std::make_unique<FramePool>(std::move(spans));
  } else if (longest > slot_bytes_) {
    return {CameraErrc::kBuffers, 0, "buffer larger than at start-up"};
  }
  for (std::uint32_t i = 0; i < buffer_count_; ++i) {
    if (int r = io_.map_fixed(reservation_ + i * slot_bytes_, bufs[i].length, fd_,
                              static_cast<off_t>(bufs[i].m.offset));
        r < 0) {
      return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kMap, -r, "mmap"};
    }
    mapped_[i] = true;
  }
  for (std::uint32_t i = 0; i < buffer_count_; ++i) {
    if (int r = queue_buffer(i); r < 0) {
      return {r == -ENODEV ? CameraErrc::kNoDevice : CameraErrc::kBuffers, -r, "VIDIOC_QBUF"};
    }
  }
  return {};
}

std::string V4l2Camera::explain(const Failure& f) const {
  const std::string dev = settings_.device == path_.data()
                              ? settings_.device
                              : settings_.device + " (" + path_.data() + ")";
  const std::string who =
      dev + (detail_.driver[0] != '\0'
                 ? " [" + text(detail_.driver.data()) + " '" + text(detail_.card.data()) + "']"
                 : std::string());
  switch (f.code) {
    case CameraErrc::kOpen: return "cannot open " + dev + ": " + errno_text(f.error_number);
    case CameraErrc::kNotCapture: {
      if (f.error_number != 0) {
        return who + ": " + f.what + " failed: " + errno_text(f.error_number) +
               " (not a V4L2 device?)";
      }
      char caps[16];
      std::snprintf(caps, sizeof caps, "0x%08x", detail_.device_caps);
      std::string m =
          who + ": not a video capture device with streaming I/O (device caps " + caps + ")";
      if ((detail_.device_caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0) {
        m += "; it is multi-planar (VIDEO_CAPTURE_MPLANE), which deckhand does not read";
      }
      return m;
    }
    case CameraErrc::kFormat:
      if (f.error_number != 0) {
        return who + ": " + f.what + " failed: " + errno_text(f.error_number);
      }
      if (detail_.granted_fourcc != 0 && detail_.granted_fourcc != settings_.fourcc &&
          offer_.offers(settings_.fourcc)) {
        return who + ": asked for " + fourcc_text(settings_.fourcc) + ", the driver set " +
               fourcc_text(detail_.granted_fourcc);
      }
      return format_refusal(offer_, settings_.fourcc, who);
    case CameraErrc::kSize: {
      std::string m = who + ": asked for " + std::to_string(settings_.width_px) + "x" +
                      std::to_string(settings_.height_px) + " " + fourcc_text(settings_.fourcc) +
                      ", the device granted " + std::to_string(detail_.granted_width) + "x" +
                      std::to_string(detail_.granted_height) +
                      " (the camera calibration is for one size); it offers ";
      if (detail_.is_stepwise) {
        const auto& s = detail_.stepwise;
        m += std::to_string(s[0]) + ".." + std::to_string(s[1]) + " (step " + std::to_string(s[2]) +
             ") x " + std::to_string(s[3]) + ".." + std::to_string(s[4]) + " (step " +
             std::to_string(s[5]) + ")";
      } else if (detail_.size_count == 0) {
        m += "no size list (VIDIOC_ENUM_FRAMESIZES unsupported)";
      }
      for (std::size_t i = 0; i < detail_.size_count; ++i) {
        m += (i == 0 ? "" : ", ") + std::to_string(detail_.sizes[i][0]) + "x" +
             std::to_string(detail_.sizes[i][1]);
      }
      return m;
    }
    case CameraErrc::kControl: {
      const bool gain = detail_.control_is_gain;
      const std::string name =
          gain ? "gain (V4L2_CID_GAIN)" : "exposure (V4L2_CID_EXPOSURE_ABSOLUTE)";
      if (f.what == kMissing) {
        std::string m = who + ": config sets " + (gain ? "gain" : "exposure_us") +
                        " but the device has no " + name + " control; its controls: ";
        for (std::size_t i = 0; i < detail_.control_count; ++i) {
          m += (i == 0 ? "" : ", ") + text(detail_.controls[i].data());
        }
        if (detail_.control_count == 0) {
          m += "none";
        }
        return m;
      }
      if (f.what == kOutOfRange) {
        const std::int64_t scale = gain ? 1 : 100;
        return who + ": " +
               (gain ? "gain " + std::to_string(settings_.gain)
                     : "exposure_us " + std::to_string(settings_.exposure_us)) +
               " is outside the device's range " + std::to_string(detail_.control_min * scale) +
               ".." + std::to_string(detail_.control_max * scale);
      }
      return who + ": " + f.what + " failed: " + errno_text(f.error_number);
    }
    case CameraErrc::kBuffers:
    case CameraErrc::kMap:
    case CameraErrc::kStream:
    case CameraErrc::kFrameRate:
    case CameraErrc::kNoDevice:
      return who + ": " + f.what + " failed" +
             (f.error_number != 0 ? ": " + errno_text(f.error_number) : std::string());
    case CameraErrc::kOk:
    case CameraErrc::kState: break;
  }
  return who + ": " + errc_name(f.code);
}

}  // namespace deckhand::camera
