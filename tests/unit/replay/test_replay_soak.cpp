// Soak (issue 10): `--loop` over a small dump for a long run with the resident set sampled from
// /proc/self/statm; after warm-up it must stay flat (no growth with the frame count: the stage
// statistics are fixed-size histograms, the CSV writer reuses its line). The short form runs
// everywhere, sanitizers included; the million-frame form is labelled slow.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "geometry/camera_file.h"
#include "replay/replay_runner.h"
#include "tests/unit/moire/moire_scenes.h"

#if defined(__SANITIZE_ADDRESS__)
// ASan parks freed blocks in a quarantine (256 MB, and 1 MB per thread, by default) instead of
// reusing them, so every short-lived allocation grows the resident set by itself and the bound
// below would measure the quarantine. With it off, freed blocks are reused as in the other builds
// and the bound keeps its meaning; LeakSanitizer still checks for leaks at exit.
extern "C" const char* __asan_default_options() {
  return "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
}
#endif

namespace deckhand::replay {
namespace {

namespace fs = std::filesystem;

long rss_pages() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  long size = 0, resident = 0;
  if (f == nullptr || std::fscanf(f, "%ld %ld", &size, &resident) != 2) {
    ADD_FAILURE() << "cannot read /proc/self/statm";
  }
  if (f != nullptr) {
    std::fclose(f);
  }
  return resident;
}

// 8 rendered MT-1 frames, either from cam-moire (640x480: every frame gives a pose, ~1,500
// frames/s here) or from a 160x120 camera (its lens scaled by 1/4: the estimator finds no target
// and rejects each frame, ~50,000 frames/s — the path for a million-frame run).
const std::string kSoakDir = std::string(DECKHAND_BINARY_DIR) + "/replay_soak";

std::string cam_160_path() {
  return kSoakDir + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() +
         ".cam-160.toml";
}

std::string make_dump(bool small) {
  fs::create_directories(kSoakDir);
  const std::string cam_path = cam_160_path();
  std::ofstream(cam_path) << "name = \"cam-160\"\nwidth_px = 160\nheight_px = 120\n"
                             "pixel_format = \"YUYV\"\n[intrinsics]\nfx_px = 150.0\n"
                             "fy_px = 150.0\ncx_px = 79.5\ncy_px = 59.5\n";
  // One dump per test, so that the short and the long forms may run at the same time.
  const std::string path =
      kSoakDir + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".raw";
  const CameraFile cam = small ? load_camera_file(cam_path) : moire::test::cam_moire();
  const TargetFile tf = moire::test::mt1();
  render::Renderer r(cam, tf);
  std::ofstream dump(path, std::ios::binary);
  for (int i = 0; i < 8; ++i) {
    render::RenderRequest req;
    req.target_from_body = moire::test::pose_from(0.005 * i, 0.0, -0.55, 1.0, -1.0, 30.0 + i);
    req.seed = 40 + static_cast<std::uint64_t>(i);
    const auto f = r.render(req);
    dump.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
  }
  return path;
}

void soak(std::uint64_t loops, bool small) {
  const std::string dump = make_dump(small);
  ReplayOptions o;
  o.dump_path = dump;
  o.camera_path =
      small ? cam_160_path() : std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-moire.toml";
  o.target_path = std::string(DECKHAND_SOURCE_DIR) + "/config/targets/mt1.toml";
  o.out_path = "/dev/null";  // the rows are formatted and written; only the disk is spared
  o.loops = loops;
  const std::uint64_t total = loops * 8;
  const std::uint64_t warm = total / 10;
  const std::uint64_t every = std::max<std::uint64_t>(1, total / 200);
  long rss_warm = 0, rss_max = 0;
  std::uint64_t samples = 0;
  o.progress = [&](std::uint64_t done, std::uint64_t) {
    if (done % every != 0) {
      return;
    }
    const long r = rss_pages();
    if (done <= warm) {
      rss_warm = std::max(rss_warm, r);
    } else {
      rss_max = std::max(rss_max, r);
      ++samples;
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  const ReplaySummary s = run_replay(o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(s.error) << s.error->text();
  EXPECT_EQ(s.frames_processed, total);
  EXPECT_EQ(s.loops_done, loops);
  if (!small) {
    EXPECT_EQ(s.frames_ok, total) << "the full-size scene gives a pose in every frame";
  }
  ASSERT_GE(samples, 100u);
  const long page_kb = ::sysconf(_SC_PAGESIZE) / 1024;
  std::printf(
      "soak: %llu frames in %.1f s (%.0f frames/s), %llu ok; RSS after warm-up %ld kB, "
      "max later %ld kB\n",
      static_cast<unsigned long long>(total), secs, static_cast<double>(total) / secs,
      static_cast<unsigned long long>(s.frames_ok), rss_warm * page_kb, rss_max * page_kb);
  // Flat: a leak of even 8 bytes a frame would add 8 MB over a million frames.
  EXPECT_LE((rss_max - rss_warm) * page_kb, 512) << "RSS grew after warm-up";
}

TEST(ReplaySoak, Short) {
  soak(250, false);  // 2,000 measured frames: fits ASan and qemu-user
}

TEST(ReplaySoak, MillionFrames) {
  soak(125'000, true);  // 1,000,000 rejected frames
}

TEST(ReplaySoak, MeasuredFrames) {
  soak(10'000, false);  // 80,000 measured frames (about a minute here under load)
}

}  // namespace
}  // namespace deckhand::replay
