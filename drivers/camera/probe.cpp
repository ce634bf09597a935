#include "drivers/camera/probe.h"

#include <fcntl.h>
#include <linux/videodev2.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "drivers/camera/formats.h"

namespace deckhand::camera {
namespace {

template <std::size_t N>
std::string text(const std::uint8_t (&s)[N]) {
  return std::string(reinterpret_cast<const char*>(s),
                     strnlen(reinterpret_cast<const char*>(s), N));
}

std::string rates(V4l2Io& io, int fd, std::uint32_t code, std::uint32_t w, std::uint32_t h) {
  std::string out;
  for (std::uint32_t i = 0; i < 32; ++i) {
    v4l2_frmivalenum iv{};
    iv.index = i;
    iv.pixel_format = code;
    iv.width = w;
    iv.height = h;
    if (io.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &iv) < 0) {
      break;
    }
    char buf[64];
    if (iv.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      const FrameInterval f{iv.discrete.numerator, iv.discrete.denominator};
      std::snprintf(buf, sizeof buf, "%s%g", out.empty() ? "" : ", ", f.fps());
      out += buf;
    } else {
      const FrameInterval lo{iv.stepwise.max.numerator, iv.stepwise.max.denominator};
      const FrameInterval hi{iv.stepwise.min.numerator, iv.stepwise.min.denominator};
      std::snprintf(buf, sizeof buf, "%g..%g", lo.fps(), hi.fps());
      out += buf;
      break;
    }
  }
  return out.empty() ? out : " (" + out + " fps)";
}

}  // namespace

CameraStatus probe_device(const std::string& path, DeviceDescription& description, V4l2Io& io) {
  DeviceDescription& d = description;
  d = DeviceDescription();
  d.path = path;
  char resolved[PATH_MAX];
  d.node = io.resolve_path(path.c_str(), resolved, sizeof resolved) == 0 ? resolved : path;
  const int fd = io.open(d.node.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return {CameraErrc::kOpen, -fd, "cannot open " + path + ": " + std::strerror(-fd)};
  }
  v4l2_capability cap{};
  if (int r = io.ioctl(fd, VIDIOC_QUERYCAP, &cap); r < 0) {
    io.close(fd);
    return {CameraErrc::kNotCapture, -r,
            path + ": VIDIOC_QUERYCAP failed: " + std::strerror(-r) + " (not a V4L2 device?)"};
  }
  d.driver = text(cap.driver);
  d.card = text(cap.card);
  d.bus_info = text(cap.bus_info);
  d.device_caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  const std::uint32_t need = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  d.capture = (d.device_caps & need) == need;

  for (std::uint32_t i = 0; i < 64; ++i) {
    v4l2_input in{};
    in.index = i;
    if (io.ioctl(fd, VIDIOC_ENUMINPUT, &in) < 0) {
      break;
    }
    d.inputs.push_back(text(in.name));
  }
  int input = -1;
  if (io.ioctl(fd, VIDIOC_G_INPUT, &input) >= 0) {
    d.current_input = input;
  }
  for (std::uint32_t i = 0; i < 64; ++i) {
    v4l2_fmtdesc f{};
    f.index = i;
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (io.ioctl(fd, VIDIOC_ENUM_FMT, &f) < 0) {
      break;
    }
    ProbedFormat pf;
    pf.fourcc = f.pixelformat;
    pf.description = text(f.description);
    pf.usable = pixel_format_of(f.pixelformat).has_value();
    for (std::uint32_t j = 0; j < 64; ++j) {
      v4l2_frmsizeenum s{};
      s.index = j;
      s.pixel_format = f.pixelformat;
      if (io.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) < 0) {
        break;
      }
      if (s.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        pf.sizes.push_back(std::to_string(s.discrete.width) + "x" +
                           std::to_string(s.discrete.height) +
                           rates(io, fd, f.pixelformat, s.discrete.width, s.discrete.height));
      } else {
        pf.sizes.push_back(
            std::to_string(s.stepwise.min_width) + ".." + std::to_string(s.stepwise.max_width) +
            " step " + std::to_string(s.stepwise.step_width) + " x " +
            std::to_string(s.stepwise.min_height) + ".." + std::to_string(s.stepwise.max_height) +
            " step " + std::to_string(s.stepwise.step_height));
        break;
      }
    }
    d.formats.push_back(std::move(pf));
  }
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (io.ioctl(fd, VIDIOC_QUERYCTRL, &q) >= 0) {
    if (q.type != V4L2_CTRL_TYPE_CTRL_CLASS && (q.flags & V4L2_CTRL_FLAG_DISABLED) == 0) {
      ProbedControl c;
      c.id = q.id;
      c.name = text(q.name);
      c.minimum = q.minimum;
      c.maximum = q.maximum;
      c.inactive = (q.flags & V4L2_CTRL_FLAG_INACTIVE) != 0;
      v4l2_control v{q.id, 0};
      if ((q.flags & V4L2_CTRL_FLAG_WRITE_ONLY) == 0 && q.type != V4L2_CTRL_TYPE_BUTTON &&
          io.ioctl(fd, VIDIOC_G_CTRL, &v) >= 0) {
        c.value = v.value;
      }
      d.controls.push_back(std::move(c));
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  io.close(fd);
  return CameraStatus::success();
}

std::string format_report(const DeviceDescription& d) {
  char caps[16];
  std::snprintf(caps, sizeof caps, "0x%08x", d.device_caps);
  std::string s = "device " + d.path + (d.node != d.path ? " -> " + d.node : "") + "\n";
  s += "  driver " + d.driver + ", card '" + d.card + "', bus " + d.bus_info + ", caps " + caps +
       (d.capture ? " (video capture, streaming)" : " (NOT a streaming video capture device)") +
       "\n";
  for (std::size_t i = 0; i < d.inputs.size(); ++i) {
    s += "  input " + std::to_string(i) + ": " + d.inputs[i] +
         (static_cast<int>(i) == d.current_input ? " (current)" : "") + "\n";
  }
  for (const ProbedFormat& f : d.formats) {
    s += "  format " + fourcc_text(f.fourcc) + " (" + f.description + ")" +
         (f.usable ? " [usable]" : "") + "\n";
    for (const std::string& size : f.sizes) {
      s += "    " + size + "\n";
    }
  }
  for (const ProbedControl& c : d.controls) {
    s += "  control " + c.name + " = " + std::to_string(c.value) + " [" +
         std::to_string(c.minimum) + ".." + std::to_string(c.maximum) + "]" +
         (c.inactive ? " inactive" : "") + "\n";
  }
  return s;
}

}  // namespace deckhand::camera
