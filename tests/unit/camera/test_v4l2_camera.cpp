// V4l2Camera against the scripted device: negotiation and its messages, zero-copy streaming
// through the FramePool, re-queue on release, drop/error/stall accounting, unplug and
// reconnect, and no allocation after start().
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <atomic>
#include <thread>

#include "core/alloc_counter.h"
#include "core/log.h"
#include "core/spsc_ring.h"
#include "drivers/camera/probe.h"
#include "drivers/camera/v4l2_camera.h"
#include "fake_v4l2_device.h"

namespace deckhand::camera {
namespace {

using testing::FakeV4l2Device;

CaptureSettings settings_for(const FakeV4l2Device& dev, std::uint32_t code = V4L2_PIX_FMT_YUYV) {
  CaptureSettings s;
  s.device = dev.config().path;
  s.fourcc = code;
  s.width_px = 64;
  s.height_px = 48;
  s.fps = 30;
  s.buffers = 4;
  s.stall_timeout_ns = 5 * kNsPerMs;
  s.reconnect_min_ns = 0;  // the fake's time does not pass; no need to wait in tests
  s.reconnect_max_ns = 0;
  return s;
}

CaptureEvent next_kind(V4l2Camera& cam, CaptureEventKind want) {
  CaptureEvent e = cam.next();
  EXPECT_EQ(event_name(e.kind), std::string(event_name(want)));
  return e;
}

bool frame_matches_pattern(const FrameRef& f, std::uint32_t device_sequence) {
  const auto bytes = f.bytes();
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] != FakeV4l2Device::pattern(device_sequence, i)) {
      return false;
    }
  }
  return !bytes.empty();
}

TEST(V4l2Camera, GrantsWhatItAskedForAndReportsIt) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  const CameraStatus s = cam.start(settings_for(dev));
  ASSERT_TRUE(s.ok()) << s.message;
  const GrantedFormat& g = cam.granted();
  EXPECT_EQ(g.format, PixelFormat::kYuyv);
  EXPECT_EQ(g.width_px, 64);
  EXPECT_EQ(g.height_px, 48);
  EXPECT_EQ(g.stride_bytes, 128u);
  EXPECT_EQ(g.image_bytes, 128u * 48u);
  EXPECT_DOUBLE_EQ(g.fps, 30.0);
  EXPECT_TRUE(g.fps_settable);
  EXPECT_EQ(g.buffers, 4);
  EXPECT_EQ(g.driver, "fake");
  EXPECT_EQ(dev.interval_num(), 1u);
  EXPECT_EQ(dev.interval_den(), 30u);
  EXPECT_TRUE(dev.streaming());
  EXPECT_EQ(dev.queued(), 4u);  // every buffer handed to the kernel at start
  EXPECT_NE(describe(g).find("YUYV 64x48"), std::string::npos);
}

TEST(V4l2Camera, ReportsTheRateTheDeviceGrantedNotTheOneAskedFor) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  CaptureSettings s = settings_for(dev);
  s.fps = 120;  // the fake sensor tops out at 60
  ASSERT_TRUE(cam.start(s).ok());
  EXPECT_DOUBLE_EQ(cam.granted().fps, 60.0);
}

TEST(V4l2Camera, DeviceWithoutFrameRateControlIsReportedFixed) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.timeperframe = false;
  dev.configure(c);
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  EXPECT_FALSE(cam.granted().fps_settable);
  EXPECT_DOUBLE_EQ(cam.granted().fps, 0.0);
  EXPECT_NE(describe(cam.granted()).find("frame rate not reported"), std::string::npos);
}

TEST(V4l2Camera, RefusesAFormatItDoesNotReadListingTheDevicesFormats) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  const CameraStatus s = cam.start(settings_for(dev, V4L2_PIX_FMT_NV12));
  EXPECT_EQ(s.code, CameraErrc::kFormat);
  EXPECT_NE(s.message.find("/dev/video7"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("NV12 refused: deckhand reads GREY, YUYV and RGB24"), std::string::npos)
      << s.message;
  for (const char* f : {"GREY (8-bit Greyscale) [usable]", "YUYV (YUYV 4:2:2) [usable]",
                        "RGB3 (24-bit RGB 8-8-8) [usable]", "NV12 (Y/UV 4:2:0)"}) {
    EXPECT_NE(s.message.find(f), std::string::npos) << f << " in: " << s.message;
  }
  EXPECT_FALSE(cam.streaming());
  EXPECT_EQ(dev.open_count(), 0);  // nothing left open
}

TEST(V4l2Camera, RefusesAFormatTheDeviceDoesNotOffer) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.formats = {{V4L2_PIX_FMT_YUYV, "YUYV 4:2:2"}, {V4L2_PIX_FMT_MJPEG, "Motion-JPEG"}};
  dev.configure(c);
  V4l2Camera cam(dev);
  const CameraStatus s = cam.start(settings_for(dev, V4L2_PIX_FMT_GREY));
  EXPECT_EQ(s.code, CameraErrc::kFormat);
  EXPECT_NE(s.message.find("GREY refused: the device does not offer it"), std::string::npos)
      << s.message;
  EXPECT_NE(s.message.find("MJPG (Motion-JPEG)"), std::string::npos) << s.message;
}

TEST(V4l2Camera, RefusesAnotherSizeNamingTheSizesOnOffer) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.fixed_width = 752;
  c.fixed_height = 480;
  c.sizes = {{752, 480}, {376, 240}};
  dev.configure(c);
  V4l2Camera cam(dev);
  const CameraStatus s = cam.start(settings_for(dev));
  EXPECT_EQ(s.code, CameraErrc::kSize);
  EXPECT_NE(s.message.find("asked for 64x48 YUYV, the device granted 752x480"), std::string::npos)
      << s.message;
  EXPECT_NE(s.message.find("752x480, 376x240"), std::string::npos) << s.message;
}

TEST(V4l2Camera, RefusesANonCaptureDeviceAndNamesMultiPlanar) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.device_caps = V4L2_CAP_VIDEO_CAPTURE_MPLANE | V4L2_CAP_STREAMING;
  dev.configure(c);
  V4l2Camera cam(dev);
  const CameraStatus s = cam.start(settings_for(dev));
  EXPECT_EQ(s.code, CameraErrc::kNotCapture);
  EXPECT_NE(s.message.find("multi-planar"), std::string::npos) << s.message;
}

TEST(V4l2Camera, MissingNodeIsAnOpenErrorNamingIt) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  CaptureSettings s = settings_for(dev);
  s.device = "/dev/v4l/by-id/usb-nothing-video-index0";
  const CameraStatus st = cam.start(s);
  EXPECT_EQ(st.code, CameraErrc::kOpen);
  EXPECT_EQ(st.error_number, ENOENT);
  EXPECT_NE(st.message.find("cannot open /dev/v4l/by-id/usb-nothing-video-index0"),
            std::string::npos)
      << st.message;
}

TEST(V4l2Camera, SetsGainWithAutoGainOffAndReadsItBack) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  CaptureSettings s = settings_for(dev);
  s.gain = 42;
  ASSERT_TRUE(cam.start(s).ok());
  EXPECT_EQ(dev.control(V4L2_CID_AUTOGAIN), 0);
  EXPECT_EQ(dev.control(V4L2_CID_GAIN), 42);
  EXPECT_EQ(cam.granted().gain, 42);
}

TEST(V4l2Camera, GainOutOfRangeNamesTheRange) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  CaptureSettings s = settings_for(dev);
  s.gain = 300;
  const CameraStatus st = cam.start(s);
  EXPECT_EQ(st.code, CameraErrc::kControl);
  EXPECT_NE(st.message.find("gain 300 is outside the device's range 0..255"), std::string::npos)
      << st.message;
}

TEST(V4l2Camera, ExposureInHundredMicrosecondUnitsWithAutoExposureOff) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.exposure = true;
  dev.configure(c);
  V4l2Camera cam(dev);
  CaptureSettings s = settings_for(dev);
  s.exposure_us = 8040;  // 80.4 units -> 80
  ASSERT_TRUE(cam.start(s).ok());
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_ABSOLUTE), 80);
  EXPECT_EQ(cam.granted().exposure_us, 8000);
}

TEST(V4l2Camera, MissingExposureControlListsTheDevicesControls) {
  FakeV4l2Device dev;  // gain only
  V4l2Camera cam(dev);
  CaptureSettings s = settings_for(dev);
  s.exposure_us = 5000;
  const CameraStatus st = cam.start(s);
  EXPECT_EQ(st.code, CameraErrc::kControl);
  EXPECT_NE(st.message.find("no exposure (V4L2_CID_EXPOSURE_ABSOLUTE) control"), std::string::npos)
      << st.message;
  EXPECT_NE(st.message.find("its controls: Gain, Automatic, Gain"), std::string::npos)
      << st.message;
}

TEST(V4l2Camera, FramesAreTheKernelBuffersThemselves) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  ASSERT_TRUE(dev.produce());
  CaptureEvent e = next_kind(cam, CaptureEventKind::kFrame);
  ASSERT_TRUE(e.frame);
  // No copy: the frame's bytes are the device's mapping of that buffer.
  EXPECT_EQ(e.frame.bytes().data(), dev.mapping(e.frame.index()));
  EXPECT_EQ(e.frame.bytes().size(), 128u * 48u);
  EXPECT_TRUE(frame_matches_pattern(e.frame, 1000));
  const ImageView v = e.frame.view();
  EXPECT_EQ(v.width, 64);
  EXPECT_EQ(v.stride_bytes, 128u);
  EXPECT_EQ(v.format, PixelFormat::kYuyv);
  EXPECT_EQ(e.frame.info().t_capture_ns, dev.config().t0_ns);
  EXPECT_EQ(e.frame.info().sequence, 0u);  // normalised against the first frame
}

TEST(V4l2Camera, StrideWithRowPaddingIsHonoured) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.row_padding = 32;
  dev.configure(c);
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev, V4L2_PIX_FMT_GREY)).ok());
  EXPECT_EQ(cam.granted().stride_bytes, 96u);
  EXPECT_EQ(cam.granted().image_bytes, 96u * 48u);
}

TEST(V4l2Camera, BufferGoesBackToTheKernelWhenTheLastRefIsDropped) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  dev.produce();
  CaptureEvent e = next_kind(cam, CaptureEventKind::kFrame);
  FrameRef copy = e.frame;  // a second consumer
  EXPECT_EQ(dev.queued(), 3u);
  next_kind(cam, CaptureEventKind::kStalled);
  EXPECT_EQ(dev.queued(), 3u);  // still held twice
  e.frame.reset();
  next_kind(cam, CaptureEventKind::kStalled);
  EXPECT_EQ(dev.queued(), 3u);  // still held once
  copy.reset();
  next_kind(cam, CaptureEventKind::kStalled);
  EXPECT_EQ(dev.queued(), 4u);  // re-queued at the next step
}

TEST(V4l2Camera, SequenceGapsAreCountedAsDroppedFrames) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  dev.produce();
  EXPECT_EQ(next_kind(cam, CaptureEventKind::kFrame).frame.info().sequence, 0u);
  dev.skip(3);
  dev.produce();
  CaptureEvent e = next_kind(cam, CaptureEventKind::kFrame);
  EXPECT_EQ(e.dropped, 3u);
  EXPECT_EQ(e.frame.info().sequence, 4u);
  EXPECT_TRUE(frame_matches_pattern(e.frame, 1004));
  EXPECT_EQ(cam.stats().dropped, 3u);
  EXPECT_EQ(cam.stats().frames, 2u);
}

TEST(V4l2Camera, FlaggedBuffersAreFrameErrorsAndGoStraightBack) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  dev.produce(V4L2_BUF_FLAG_ERROR);
  CaptureEvent e = next_kind(cam, CaptureEventKind::kFrameError);
  EXPECT_FALSE(e.frame);
  EXPECT_EQ(dev.queued(), 4u);
  dev.produce(0, 100);  // short: less than one image
  next_kind(cam, CaptureEventKind::kFrameError);
  dev.produce();
  CaptureEvent ok = next_kind(cam, CaptureEventKind::kFrame);
  EXPECT_EQ(ok.dropped, 0u);  // the bad buffers were seen, not lost
  EXPECT_EQ(ok.frame.info().sequence, 2u);
  EXPECT_EQ(cam.stats().frame_errors, 1u);
  EXPECT_EQ(cam.stats().short_frames, 1u);
  EXPECT_EQ(cam.stats().frames, 1u);
}

TEST(V4l2Camera, NoFrameWithinTheTimeoutIsAStall) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  next_kind(cam, CaptureEventKind::kStalled);
  next_kind(cam, CaptureEventKind::kStalled);
  EXPECT_EQ(cam.stats().stalls, 2u);
  dev.interrupt_next_poll();  // a signal is not a stall or an error
  dev.produce();
  next_kind(cam, CaptureEventKind::kFrame);
  EXPECT_EQ(cam.stats().stalls, 2u);
}

TEST(V4l2Camera, NeverLetsTheKernelRunDry) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  std::vector<FrameRef> held;
  for (int i = 0; i < 3; ++i) {
    dev.produce();
    held.push_back(next_kind(cam, CaptureEventKind::kFrame).frame);
  }
  EXPECT_EQ(dev.queued(), 1u);
  dev.produce();  // the pipeline holds three: lending the fourth would leave none queued
  next_kind(cam, CaptureEventKind::kOverrun);
  EXPECT_EQ(dev.queued(), 1u);
  EXPECT_EQ(cam.stats().overruns, 1u);
  held.pop_back();
  dev.produce();
  next_kind(cam, CaptureEventKind::kFrame);  // a released buffer went back first
  EXPECT_EQ(dev.lost_frames(), 0u);
}

TEST(V4l2Camera, DriverTimestampsOnlyWhenMonotonic) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.monotonic_timestamps = false;
  dev.configure(c);
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  const std::int64_t before = monotonic_ns();
  dev.produce();
  CaptureEvent e = next_kind(cam, CaptureEventKind::kFrame);
  EXPECT_GE(e.frame.info().t_capture_ns, before);  // dequeue time, not the driver's
  EXPECT_EQ(cam.stats().timestamp_fallbacks, 1u);
}

TEST(V4l2Camera, UnplugWaitsForThePipelineThenReconnectsAtTheSameAddresses) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  dev.produce();
  CaptureEvent held = next_kind(cam, CaptureEventKind::kFrame);
  const std::uint8_t* address = held.frame.bytes().data();
  dev.unplug();
  CaptureEvent gone = next_kind(cam, CaptureEventKind::kDisconnected);
  EXPECT_EQ(gone.error_number, ENODEV);
  // A consumer still reads the frame: the buffer stays mapped, the device stays open.
  next_kind(cam, CaptureEventKind::kReconnecting);
  EXPECT_EQ(dev.open_count(), 1);
  EXPECT_TRUE(frame_matches_pattern(held.frame, 1000));
  held.frame.reset();
  CaptureEvent attempt = next_kind(cam, CaptureEventKind::kReconnecting);
  EXPECT_EQ(dev.open_count(), 0);  // released, then one attempt failed: node gone
  EXPECT_EQ(attempt.attempts, 1u);
  EXPECT_EQ(attempt.error_number, ENOENT);
  next_kind(cam, CaptureEventKind::kReconnecting);
  dev.replug();
  CaptureEvent back = next_kind(cam, CaptureEventKind::kReconnected);
  EXPECT_EQ(back.attempts, 3u);
  EXPECT_TRUE(cam.streaming());
  EXPECT_EQ(dev.pixelformat(), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));
  dev.produce();
  CaptureEvent e = next_kind(cam, CaptureEventKind::kFrame);
  EXPECT_EQ(e.frame.info().sequence, 1u);  // continues; the device restarted at 1000
  EXPECT_EQ(e.dropped, 0u);
  EXPECT_TRUE(frame_matches_pattern(e.frame, 1000));
  EXPECT_EQ(e.frame.bytes().data(), address);  // same slot, same address: the pool is reused
  EXPECT_EQ(cam.stats().disconnects, 1u);
  EXPECT_EQ(cam.stats().reconnects, 1u);
  EXPECT_EQ(cam.stats().reconnect_failures, 2u);
}

TEST(V4l2Camera, ADifferentDeviceAtThePathIsNotAcceptedOnReconnect) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  dev.unplug();
  next_kind(cam, CaptureEventKind::kDisconnected);
  FakeV4l2Device::Config other;
  other.formats = {{V4L2_PIX_FMT_MJPEG, "Motion-JPEG"}};
  dev.configure(other);
  dev.replug();
  for (int i = 0; i < 3; ++i) {
    CaptureEvent e = next_kind(cam, CaptureEventKind::kReconnecting);
    EXPECT_EQ(e.attempts, static_cast<std::uint32_t>(i + 1));
  }
  EXPECT_EQ(dev.open_count(), 0);
  EXPECT_FALSE(cam.streaming());
}

TEST(V4l2Camera, IoctlErrorMidStreamMeansReopen) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  dev.produce();
  dev.fail_next(VIDIOC_DQBUF, EIO);
  CaptureEvent e = next_kind(cam, CaptureEventKind::kDisconnected);
  EXPECT_EQ(e.error_number, EIO);
  next_kind(cam, CaptureEventKind::kReconnected);  // the device is still there
  dev.produce();
  next_kind(cam, CaptureEventKind::kFrame);
}

TEST(V4l2Camera, NothingAllocatesAfterStartUpEvenThroughAReconnect) {
  ASSERT_TRUE(allocation_counter_active());
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  std::uint64_t frames = 0;
  AllocationScope scope;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 20; ++i) {
      dev.produce(i == 7 ? V4L2_BUF_FLAG_ERROR : 0);
      if (i == 11) {
        dev.skip(2);
      }
      CaptureEvent e = cam.next();
      frames += e.kind == CaptureEventKind::kFrame ? 1 : 0;
    }
    cam.next();  // a stall
    dev.unplug();
    cam.next();  // disconnected
    cam.next();  // released; attempt fails
    dev.replug();
    CaptureEvent back = cam.next();
    EXPECT_EQ(back.kind, CaptureEventKind::kReconnected);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(frames, 57u);
  EXPECT_EQ(cam.stats().reconnects, 3u);
}

TEST(V4l2Camera, LogsStallUnplugAndReconnectThroughItsChannelWithoutAllocating) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  LogDrain drain(LogDrainOptions{}, out);
  LogChannel& channel = drain.make_channel("dh-capture");
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  cam.set_log(&channel);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  {
    AllocationScope scope;  // logging from the capture thread is a ring push, nothing more
    cam.next();             // stall begins: logged once ...
    cam.next();             // ... not again while it lasts
    dev.produce();
    cam.next();  // frames again
    dev.unplug();
    cam.next();
    cam.next();
    dev.replug();
    cam.next();
    EXPECT_EQ(scope.allocations(), 0u);
  }
  drain.drain();
  std::fflush(out);
  std::rewind(out);
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, out) != nullptr) {
    text += buf;
  }
  std::fclose(out);
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
      ++n;
    }
    return n;
  };
  EXPECT_EQ(count("camera: stalled, no frame for 5 ms"), 1u) << text;
  EXPECT_EQ(count("camera: frames again after a stall (frame 0)"), 1u) << text;
  EXPECT_EQ(count("camera: device lost (errno 19)"), 1u) << text;
  EXPECT_EQ(count("camera: reconnected after 2 attempts"), 1u) << text;
}

TEST(V4l2Camera, ConsumersOnAnotherThreadReleaseBuffers) {
  // The capture thread lends frames to a consumer thread through a ring; the consumer checks
  // and drops them; every buffer keeps coming back (run under TSan in CI).
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  ASSERT_TRUE(cam.start(settings_for(dev)).ok());
  SpscRing<FrameRef, 8> ring;
  std::atomic<bool> done{false};
  std::atomic<int> good{0};
  std::thread consumer([&] {
    FrameRef f;
    while (!done.load(std::memory_order_acquire) || !ring.empty_approx()) {
      if (ring.try_pop(f)) {
        if (frame_matches_pattern(f, static_cast<std::uint32_t>(1000 + f.info().sequence))) {
          good.fetch_add(1, std::memory_order_relaxed);
        }
        f.reset();
      } else {
        std::this_thread::yield();
      }
    }
  });
  int lent = 0;
  int overruns = 0;
  for (int i = 0; i < 1'000'000 && lent < 300; ++i) {
    dev.produce();
    CaptureEvent e = cam.next();
    if (e.kind == CaptureEventKind::kOverrun) {
      ++overruns;  // the consumer has not run yet: give it the CPU
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    if (e.kind == CaptureEventKind::kFrame) {
      FrameRef f = std::move(e.frame);
      while (!ring.try_push(std::move(f))) {
        std::this_thread::yield();
      }
      ++lent;
    }
  }
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_EQ(lent, 300);
  EXPECT_EQ(good.load(), 300);
  EXPECT_EQ(cam.stats().frames, 300u);
  EXPECT_EQ(cam.stats().overruns, static_cast<std::uint64_t>(overruns));
  EXPECT_EQ(dev.lost_frames(), 0u);  // the kernel always had a buffer
}

TEST(Probe, DescribesFormatsSizesRatesAndControls) {
  FakeV4l2Device dev;
  FakeV4l2Device::Config c;
  c.sizes = {{640, 480}};
  dev.configure(c);
  DeviceDescription d;
  ASSERT_TRUE(probe_device(dev.config().path, d, dev).ok());
  EXPECT_TRUE(d.capture);
  ASSERT_EQ(d.formats.size(), 4u);
  EXPECT_TRUE(d.formats[1].usable);
  EXPECT_FALSE(d.formats[3].usable);
  const std::string r = format_report(d);
  EXPECT_NE(r.find("format YUYV (YUYV 4:2:2) [usable]"), std::string::npos) << r;
  EXPECT_NE(r.find("640x480 (30, 15 fps)"), std::string::npos) << r;
  EXPECT_NE(r.find("control Gain = 100 [0..255]"), std::string::npos) << r;
  EXPECT_NE(r.find("input 0: Camera 0 (current)"), std::string::npos) << r;
  EXPECT_EQ(dev.open_count(), 0);
}

}  // namespace
}  // namespace deckhand::camera
