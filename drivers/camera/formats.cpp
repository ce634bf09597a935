#include "drivers/camera/formats.h"

#include <linux/videodev2.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "drivers/camera/capture_types.h"

namespace deckhand::camera {

std::uint32_t fourcc_of(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::kGrey: return V4L2_PIX_FMT_GREY;
    case PixelFormat::kYuyv: return V4L2_PIX_FMT_YUYV;
    case PixelFormat::kRgb24: return V4L2_PIX_FMT_RGB24;
    case PixelFormat::kY16: return V4L2_PIX_FMT_Y16;
    case PixelFormat::kZ16: return V4L2_PIX_FMT_Z16;
  }
  return 0;
}

std::optional<PixelFormat> pixel_format_of(std::uint32_t code) noexcept {
  switch (code) {
    case V4L2_PIX_FMT_GREY: return PixelFormat::kGrey;
    case V4L2_PIX_FMT_YUYV: return PixelFormat::kYuyv;
    case V4L2_PIX_FMT_RGB24: return PixelFormat::kRgb24;
    case V4L2_PIX_FMT_Y16: return PixelFormat::kY16;
    case V4L2_PIX_FMT_Z16: return PixelFormat::kZ16;
    default: return std::nullopt;
  }
}

std::string fourcc_text(std::uint32_t code) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0x7fu);
    s += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  while (!s.empty() && s.back() == ' ') {
    s.pop_back();
  }
  if ((code & (1u << 31)) != 0) {
    s += "-BE";
  }
  return s;
}

std::optional<std::uint32_t> parse_fourcc(std::string_view text) noexcept {
  if (auto f = parse_pixel_format(text)) {
    return fourcc_of(*f);
  }
  if (auto f = parse_depth_format(text)) {
    return fourcc_of(*f);
  }
  if (text.empty() || text.size() > 4) {
    return std::nullopt;
  }
  char c[4] = {' ', ' ', ' ', ' '};
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] < 0x21 || text[i] > 0x7e) {
      return std::nullopt;
    }
    c[i] = text[i];
  }
  return fourcc(c[0], c[1], c[2], c[3]);
}

bool FormatOffer::offers(std::uint32_t code) const noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    if (formats[i].fourcc == code) {
      return true;
    }
  }
  return false;
}

void FormatOffer::add(std::uint32_t code, const char* description) noexcept {
  if (count == kMax) {
    return;
  }
  OfferedFormat& f = formats[count++];
  f.fourcc = code;
  // Truncated to fit and always terminated; reads at most the 31 bytes it can keep. A loop, not
  // strncpy: GCC's -Wstringop-truncation flags strncpy once it is inlined into a caller whose
  // source is a 32-byte v4l2_fmtdesc.description (unity builds).
  f.description.fill('\0');
  for (std::size_t i = 0; i + 1 < f.description.size() && description[i] != '\0'; ++i) {
    f.description[i] = description[i];
  }
}

bool acceptable(const FormatOffer& offer, std::uint32_t wanted) noexcept {
  return pixel_format_of(wanted).has_value() && offer.offers(wanted);
}

std::string format_refusal(const FormatOffer& offer, std::uint32_t wanted,
                           std::string_view device) {
  std::string m = std::string(device) + ": pixel format " + fourcc_text(wanted) + " refused: ";
  if (!pixel_format_of(wanted)) {
    m += "deckhand reads GREY, YUYV and RGB24 (RGB3), and Y16 and Z16 for depth, only";
  } else {
    m += "the device does not offer it";
  }
  m += "; the device offers ";
  if (offer.count == 0) {
    m += "no capture formats at all";
  }
  for (std::size_t i = 0; i < offer.count; ++i) {
    const OfferedFormat& f = offer.formats[i];
    m += (i == 0 ? "" : ", ") + fourcc_text(f.fourcc) + " (" + f.description.data() + ")";
    if (pixel_format_of(f.fourcc)) {
      m += " [usable]";
    }
  }
  return m;
}

FrameInterval interval_for_fps(double fps) noexcept {
  if (!(fps > 0.0) || fps > 1e6) {
    return {};
  }
  const double rounded = std::round(fps);
  if (std::fabs(fps - rounded) < 1e-9) {
    return {1u, static_cast<std::uint32_t>(rounded)};
  }
  // Two decimals cover the broadcast rates (29.97, 59.94, 23.976 -> 23.98).
  std::uint32_t den = static_cast<std::uint32_t>(std::llround(fps * 100.0));
  std::uint32_t num = 100u;
  const std::uint32_t g = std::gcd(num, den);
  return {num / g, den / g};
}

const char* errc_name(CameraErrc c) noexcept {
  switch (c) {
    case CameraErrc::kOk: return "ok";
    case CameraErrc::kOpen: return "open";
    case CameraErrc::kNotCapture: return "not-capture";
    case CameraErrc::kFormat: return "format";
    case CameraErrc::kSize: return "size";
    case CameraErrc::kFrameRate: return "frame-rate";
    case CameraErrc::kControl: return "control";
    case CameraErrc::kBuffers: return "buffers";
    case CameraErrc::kMap: return "mmap";
    case CameraErrc::kStream: return "stream";
    case CameraErrc::kNoDevice: return "no-device";
    case CameraErrc::kState: return "state";
  }
  return "?";
}

const char* event_name(CaptureEventKind k) noexcept {
  switch (k) {
    case CaptureEventKind::kFrame: return "frame";
    case CaptureEventKind::kFrameError: return "frame-error";
    case CaptureEventKind::kOverrun: return "overrun";
    case CaptureEventKind::kStalled: return "stalled";
    case CaptureEventKind::kDisconnected: return "disconnected";
    case CaptureEventKind::kReconnecting: return "reconnecting";
    case CaptureEventKind::kReconnected: return "reconnected";
  }
  return "?";
}

std::string describe(const GrantedFormat& g) {
  char rate[64];
  if (g.fps > 0.0) {
    std::snprintf(rate, sizeof rate, "%.3f fps%s", g.fps, g.fps_settable ? "" : " (fixed)");
  } else {
    std::snprintf(rate, sizeof rate, "frame rate not reported");
  }
  std::string s = g.device_path;
  if (g.requested_device != g.device_path) {
    s += " (via " + g.requested_device + ")";
  }
  s += ": " + g.driver + " '" + g.card + "' " + g.bus_info + "; " +
       std::string(to_string(g.format)) + " " + std::to_string(g.width_px) + "x" +
       std::to_string(g.height_px) + ", stride " + std::to_string(g.stride_bytes) + " B, image " +
       std::to_string(g.image_bytes) + " B, " + rate + ", " + std::to_string(g.buffers) +
       " buffers";
  if (g.exposure_us > 0) {
    s += ", exposure " + std::to_string(g.exposure_us) + " us";
  }
  if (g.gain >= 0) {
    s += ", gain " + std::to_string(g.gain);
  }
  return s;
}

}  // namespace deckhand::camera
