#include "drivers/camera/libcamera/libcamera_camera.h"

#include <libcamera/libcamera.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "core/clock.h"
#include "drivers/camera/formats.h"

namespace deckhand::camera {
namespace {

// V4L2 RGB24 is R, G, B in memory: DRM's (and libcamera's) BGR888.
std::optional<libcamera::PixelFormat> libcamera_format(std::uint32_t v4l2_fourcc) {
  const auto f = pixel_format_of(v4l2_fourcc);
  if (!f) {
    return std::nullopt;
  }
  switch (*f) {
    case PixelFormat::kGrey: return libcamera::formats::R8;
    case PixelFormat::kYuyv: return libcamera::formats::YUYV;
    case PixelFormat::kRgb24: return libcamera::formats::BGR888;
    case PixelFormat::kY16:
    case PixelFormat::kZ16: break;  // depth modules speak V4L2 (Debian 12's libcamera has no R16)
  }
  return std::nullopt;
}

std::string list_formats(const libcamera::StreamFormats& formats) {
  std::string s;
  for (const libcamera::PixelFormat& p : formats.pixelformats()) {
    s += (s.empty() ? "" : ", ") + p.toString();
  }
  return s.empty() ? "none" : s;
}

}  // namespace

LibcameraCamera::LibcameraCamera() {
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
}

LibcameraCamera::~LibcameraCamera() {
  stop();
  if (manager_ != nullptr) {
    manager_->stop();
  }
  if (wake_fd_ >= 0) {
    ::close(wake_fd_);
  }
}

std::string LibcameraCamera::libcamera_version() {
  return libcamera::CameraManager::version();
}

std::string LibcameraCamera::no_cameras_message() {
  return "no cameras found: libcamera " + libcamera_version() +
         " has no pipeline handler for any media device on this system (it supports UVC "
         "webcams, vimc, Raspberry Pi, IPU3, RkISP1, i.MX ISI and simple CSI pipelines; a "
         "plain V4L2 device such as vivid is for `deckhand camera` instead)";
}

CameraStatus LibcameraCamera::start_manager() {
  if (manager_ != nullptr) {
    return CameraStatus::success();
  }
  // libcamera logs INFO lines to stderr by default; keep errors unless the user chose.
  ::setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 0);
  manager_ = std::make_unique<libcamera::CameraManager>();
  if (int r = manager_->start(); r < 0) {
    manager_.reset();
    return {CameraErrc::kOpen, -r,
            std::string("libcamera camera manager did not start: ") + std::strerror(-r)};
  }
  return CameraStatus::success();
}

std::vector<std::string> LibcameraCamera::camera_ids() const {
  std::vector<std::string> ids;
  if (manager_ != nullptr) {
    for (const auto& c : manager_->cameras()) {
      ids.push_back(c->id());
    }
  }
  return ids;
}

CameraStatus LibcameraCamera::start(const CaptureSettings& settings) {
  stop();
  settings_ = settings;
  if (CameraStatus s = start_manager(); !s.ok()) {
    return s;
  }
  const auto cameras = manager_->cameras();
  if (cameras.empty()) {
    return {CameraErrc::kOpen, ENODEV, no_cameras_message()};
  }
  camera_ = settings.device.empty() ? cameras.front() : manager_->get(settings.device);
  if (camera_ == nullptr) {
    std::string ids;
    for (const auto& c : cameras) {
      ids += (ids.empty() ? "" : ", ") + c->id();
    }
    return {CameraErrc::kOpen, ENOENT,
            "no libcamera camera '" + settings.device + "'; there are: " + ids};
  }
  const std::string who = "libcamera camera " + camera_->id();
  if (settings.gain >= 0) {
    return {CameraErrc::kControl, EINVAL,
            who + ": gain in device units is a V4L2 setting; libcamera uses AnalogueGain"};
  }
  if (int r = camera_->acquire(); r < 0) {
    camera_.reset();
    return {CameraErrc::kOpen, -r, who + ": cannot acquire: " + std::strerror(-r)};
  }
  acquired_ = true;
  config_ = camera_->generateConfiguration({libcamera::StreamRole::Viewfinder});
  if (config_ == nullptr || config_->size() != 1) {
    release();
    return {CameraErrc::kNotCapture, 0, who + ": no viewfinder stream"};
  }
  libcamera::StreamConfiguration& sc = config_->at(0);
  const auto want = libcamera_format(settings.fourcc);
  const auto& offered = sc.formats().pixelformats();
  if (!want || std::find(offered.begin(), offered.end(), *want) == offered.end()) {
    const std::string m = who + ": pixel format " + fourcc_text(settings.fourcc) + " refused: " +
                          (want ? "the camera does not offer it"
                                : "deckhand reads GREY, YUYV and RGB24 (RGB3) only") +
                          "; the camera offers " + list_formats(sc.formats());
    release();
    return {CameraErrc::kFormat, 0, m};
  }
  sc.pixelFormat = *want;
  sc.size = {static_cast<unsigned>(settings.width_px), static_cast<unsigned>(settings.height_px)};
  sc.bufferCount = static_cast<unsigned>(settings.buffers);
  const auto status = config_->validate();
  if (status == libcamera::CameraConfiguration::Invalid || sc.pixelFormat != *want ||
      sc.size.width != static_cast<unsigned>(settings.width_px) ||
      sc.size.height != static_cast<unsigned>(settings.height_px)) {
    std::string sizes;
    for (const auto& size : sc.formats().sizes(*want)) {
      sizes += (sizes.empty() ? "" : ", ") + size.toString();
    }
    const std::string m = who + ": asked for " + std::to_string(settings.width_px) + "x" +
                          std::to_string(settings.height_px) + " " + fourcc_text(settings.fourcc) +
                          ", libcamera adjusted it to " + sc.toString() +
                          "; sizes offered: " + (sizes.empty() ? "?" : sizes);
    release();
    return {CameraErrc::kSize, 0, m};
  }
  if (int r = camera_->configure(config_.get()); r < 0) {
    release();
    return {CameraErrc::kFormat, -r, who + ": configure failed: " + std::strerror(-r)};
  }
  stream_ = sc.stream();
  allocator_ = std::make_unique<libcamera::FrameBufferAllocator>(camera_);
  if (int r = allocator_->allocate(stream_); r < 2) {
    release();
    return {CameraErrc::kBuffers, r < 0 ? -r : ENOMEM, who + ": buffer allocation failed"};
  }
  const auto& buffers = allocator_->buffers(stream_);
  std::vector<std::span<std::uint8_t>> spans;
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    const libcamera::FrameBuffer::Plane& plane = buffers[i]->planes().front();
    const std::size_t total = plane.offset + plane.length;
    void* p = ::mmap(nullptr, total, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (p == MAP_FAILED) {
      const int e = errno;
      release();
      return {CameraErrc::kMap, e, who + ": mmap of a frame buffer failed"};
    }
    mappings_.push_back({p, total});
    spans.emplace_back(static_cast<std::uint8_t*>(p) + plane.offset, plane.length);
    std::unique_ptr<libcamera::Request> req = camera_->createRequest(i);
    if (req == nullptr || req->addBuffer(stream_, buffers[i].get()) < 0) {
      release();
      return {CameraErrc::kBuffers, 0, who + ": cannot create a request"};
    }
    requests_.push_back(std::move(req));
  }
  pool_ = std::make_unique<FramePool>(std::move(spans));

  granted_ = GrantedFormat();
  granted_.requested_device = settings.device;
  granted_.device_path = camera_->id();
  granted_.driver = "libcamera " + libcamera_version();
  granted_.card = camera_->id();
  granted_.format = *pixel_format_of(settings.fourcc);
  granted_.width_px = static_cast<int>(sc.size.width);
  granted_.height_px = static_cast<int>(sc.size.height);
  granted_.stride_bytes = sc.stride;
  granted_.image_bytes = static_cast<std::size_t>(sc.stride) * sc.size.height;
  granted_.buffers = static_cast<int>(requests_.size());

  libcamera::ControlList controls(camera_->controls());
  if (settings.fps > 0) {
    const std::int64_t frame_us = static_cast<std::int64_t>(1e6 / settings.fps);
    controls.set(libcamera::controls::FrameDurationLimits,
                 libcamera::Span<const std::int64_t, 2>({frame_us, frame_us}));
    granted_.fps = settings.fps;  // requested; libcamera reports durations per frame only
    granted_.fps_settable = true;
  }
  if (settings.exposure_us > 0) {
    controls.set(libcamera::controls::AeEnable, false);
    controls.set(libcamera::controls::ExposureTime, settings.exposure_us);
    granted_.exposure_us = settings.exposure_us;
  }
  camera_->requestCompleted.connect(this, &LibcameraCamera::on_request_completed);
  camera_->disconnected.connect(this, &LibcameraCamera::on_disconnected);
  if (int r = camera_->start(&controls); r < 0) {
    release();
    return {CameraErrc::kStream, -r, who + ": start failed: " + std::strerror(-r)};
  }
  started_ = true;
  for (std::size_t i = 0; i < requests_.size(); ++i) {
    pool_->mark_external(static_cast<std::uint32_t>(i));
    camera_->queueRequest(requests_[i].get());
  }
  sequence_ = SequenceTracker();
  stats_ = CaptureStats();
  return CameraStatus::success();
}

void LibcameraCamera::on_request_completed(libcamera::Request* request) {
  // Capacity exceeds the request count, so this never fails.
  completed_.try_push(request);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void LibcameraCamera::on_disconnected() {
  disconnected_.store(true, std::memory_order_release);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

CaptureEvent LibcameraCamera::next() noexcept {
  CaptureEvent e;
  e.kind = CaptureEventKind::kStalled;
  if (!started_) {
    e.error_number = EBADF;
    return e;
  }
  if (disconnected_.load(std::memory_order_acquire)) {
    if (!reported_disconnect_) {
      reported_disconnect_ = true;
      ++stats_.disconnects;
      e.kind = CaptureEventKind::kDisconnected;
      e.error_number = ENODEV;
      return e;
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(settings_.stall_timeout_ns));
    e.kind = CaptureEventKind::kReconnecting;
    e.error_number = ENODEV;
    return e;
  }
  pool_->reclaim([this](std::uint32_t i) {
    requests_[i]->reuse(libcamera::Request::ReuseBuffers);
    pool_->mark_external(i);
    camera_->queueRequest(requests_[i].get());
  });
  libcamera::Request* req = nullptr;
  if (!completed_.try_pop(req)) {
    pollfd p{wake_fd_, POLLIN, 0};
    const int timeout_ms = static_cast<int>(settings_.stall_timeout_ns / kNsPerMs);
    if (::poll(&p, 1, timeout_ms) <= 0) {
      ++stats_.stalls;
      return e;
    }
    std::uint64_t count = 0;
    [[maybe_unused]] const ssize_t n = ::read(wake_fd_, &count, sizeof count);
    if (!completed_.try_pop(req)) {
      return next();  // woken by a disconnect
    }
  }
  const auto index = static_cast<std::uint32_t>(req->cookie());
  const libcamera::FrameBuffer* buffer = req->findBuffer(stream_);
  const libcamera::FrameMetadata& md = buffer->metadata();
  const SequenceTracker::Step step = sequence_.observe(md.sequence);
  stats_.dropped += step.dropped;
  e.dropped = step.dropped;
  const bool bad = req->status() != libcamera::Request::RequestComplete ||
                   md.status != libcamera::FrameMetadata::FrameSuccess;
  const bool short_frame = !bad && md.planes()[0].bytesused < granted_.image_bytes;
  if (bad || short_frame) {
    stats_.frame_errors += bad ? 1 : 0;
    stats_.short_frames += short_frame ? 1 : 0;
    req->reuse(libcamera::Request::ReuseBuffers);
    camera_->queueRequest(req);
    e.kind = CaptureEventKind::kFrameError;
    return e;
  }
  const auto t_ns = static_cast<std::int64_t>(md.timestamp);
  if (stats_.frames > 0 && t_ns <= last_timestamp_ns_) {
    ++stats_.timestamp_regressions;
  }
  last_timestamp_ns_ = t_ns;
  FrameInfo& info = pool_->writable_info(index);
  info.t_capture_ns = t_ns;
  info.sequence = step.index;
  info.width = granted_.width_px;
  info.height = granted_.height_px;
  info.stride_bytes = granted_.stride_bytes;
  info.used_bytes = granted_.image_bytes;
  info.format = granted_.format;
  ++stats_.frames;
  e.kind = CaptureEventKind::kFrame;
  e.frame = pool_->lend(index);
  return e;
}

void LibcameraCamera::release() noexcept {
  if (started_) {
    camera_->stop();  // completes the queued requests as cancelled
    started_ = false;
  }
  if (camera_ != nullptr) {
    camera_->requestCompleted.disconnect(this);
    camera_->disconnected.disconnect(this);
  }
  libcamera::Request* r = nullptr;
  while (completed_.try_pop(r)) {
  }
  pool_.reset();
  for (const Mapping& m : mappings_) {
    ::munmap(m.address, m.length);
  }
  mappings_.clear();
  requests_.clear();
  if (allocator_ != nullptr && stream_ != nullptr) {
    allocator_->free(stream_);
  }
  allocator_.reset();
  config_.reset();
  stream_ = nullptr;
  if (acquired_) {
    camera_->release();
    acquired_ = false;
  }
  camera_.reset();
  disconnected_.store(false);
  reported_disconnect_ = false;
}

void LibcameraCamera::stop() noexcept {
  if (pool_ != nullptr) {
    const std::int64_t deadline = monotonic_ns() + kNsPerS;
    pool_->reclaim([](std::uint32_t) {});
    while (pool_->lent_count() > 0 && monotonic_ns() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      pool_->reclaim([](std::uint32_t) {});
    }
  }
  release();
}

}  // namespace deckhand::camera
