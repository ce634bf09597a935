// deckhand-libcamera list
// deckhand-libcamera capture [--camera ID] [--format F] [--size WxH] [--fps F]
//                            [--exposure-us U] [--count N] [--out DUMP]
//
// The libcamera flavour of `deckhand camera` (docs/camera.md): dynamically linked because
// libcamera loads IPA modules at run time. Exit status 0 on success, 1 when there is no camera
// or capture failed, 2 on a bad command line or a request the camera cannot meet.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "drivers/camera/formats.h"
#include "drivers/camera/libcamera/libcamera_camera.h"
#include "drivers/camera/raw_dump_writer.h"

namespace {

using namespace deckhand;
using namespace deckhand::camera;

int list_cameras() {
  LibcameraCamera cam;
  if (CameraStatus s = cam.start_manager(); !s.ok()) {
    std::fprintf(stderr, "deckhand-libcamera: %s\n", s.message.c_str());
    return 1;
  }
  const auto ids = cam.camera_ids();
  if (ids.empty()) {
    std::fprintf(stderr, "deckhand-libcamera: %s\n", LibcameraCamera::no_cameras_message().c_str());
    return 1;
  }
  for (const std::string& id : ids) {
    std::printf("camera %s\n", id.c_str());
  }
  return 0;
}

struct Options {
  std::string camera;
  std::string format = "YUYV";
  std::string size = "640x480";
  double fps = 30;
  int exposure_us = 0;
  int count = 30;
  std::string out;
};

int capture(const Options& o) {
  CaptureSettings s;
  s.device = o.camera;
  const auto code = parse_fourcc(o.format);
  if (!code) {
    std::fprintf(stderr, "deckhand-libcamera: --format %s: not a pixel format\n", o.format.c_str());
    return 2;
  }
  s.fourcc = *code;
  if (std::sscanf(o.size.c_str(), "%dx%d", &s.width_px, &s.height_px) != 2) {
    std::fprintf(stderr, "deckhand-libcamera: --size %s: expected WxH\n", o.size.c_str());
    return 2;
  }
  s.fps = o.fps;
  s.exposure_us = o.exposure_us;
  LibcameraCamera cam;
  if (CameraStatus st = cam.start(s); !st.ok()) {
    std::fprintf(stderr, "deckhand-libcamera: %s\n", st.message.c_str());
    return st.code == CameraErrc::kFormat || st.code == CameraErrc::kSize ? 2 : 1;
  }
  std::printf("granted: %s\n", describe(cam.granted()).c_str());
  std::unique_ptr<RawDumpWriter> dump;
  if (!o.out.empty()) {
    dump = std::make_unique<RawDumpWriter>(o.out);
  }
  int frames = 0;
  int idle = 0;
  while (frames < o.count && idle < 50) {
    CaptureEvent e = cam.next();
    if (e.kind != CaptureEventKind::kFrame) {
      idle += e.kind == CaptureEventKind::kFrameError ? 0 : 1;
      continue;
    }
    idle = 0;
    if (dump) {
      dump->write(e.frame);
    }
    ++frames;
  }
  const CaptureStats st = cam.stats();
  cam.stop();
  std::printf(
      "summary frames=%d dropped=%llu frame_errors=%llu stalls=%llu disconnects=%llu\n", frames,
      static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(st.frame_errors),
      static_cast<unsigned long long>(st.stalls), static_cast<unsigned long long>(st.disconnects));
  if (dump && !dump->close()) {
    std::fprintf(stderr, "deckhand-libcamera: writing %s failed\n", o.out.c_str());
    return 1;
  }
  return frames == o.count ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"deckhand-libcamera - the libcamera capture backend of deckhand (dynamic build)",
               "deckhand-libcamera"};
  app.require_subcommand(1);
  app.set_version_flag("-V,--version",
                       "deckhand-libcamera, libcamera " + LibcameraCamera::libcamera_version());
  app.add_subcommand("list", "List the cameras libcamera supports on this system");
  Options o;
  auto* cap = app.add_subcommand("capture", "Capture frames into a SPEC §5 raw dump");
  cap->add_option("--camera", o.camera, "libcamera camera id (default: the first)");
  cap->add_option("-f,--format", o.format, "GREY, YUYV or RGB24")->capture_default_str();
  cap->add_option("-s,--size", o.size, "WIDTHxHEIGHT")->capture_default_str();
  cap->add_option("--fps", o.fps, "Frame rate (FrameDurationLimits); 0 leaves it")
      ->capture_default_str();
  cap->add_option("--exposure-us", o.exposure_us, "Manual exposure (0: auto)");
  cap->add_option("-n,--count", o.count, "Frames")->capture_default_str();
  cap->add_option("-o,--out", o.out, "Raw dump to write (+ .ts.csv)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return cap->parsed() ? capture(o) : list_cameras();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deckhand-libcamera: %s\n", e.what());
    return 1;
  }
}
