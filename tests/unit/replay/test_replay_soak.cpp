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

#include "replay/replay_runner.h"
#include "tests/unit/moire/moire_scenes.h"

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

// 8 rendered 160x120 YUYV frames (the MT-1 scene at a small size: cheap to estimate).
std::string make_small_dump() {
  const std::string dir = std::string(DECKHAND_BINARY_DIR) + "/replay_soak";
  fs::create_directories(dir);
  const std::string path = dir + "/small.raw";
  CameraFile cam = moire::test::cam_moire(PixelFormat::kYuyv);
  cam.model.set_size(160, 120);
  const TargetFile tf = moire::test::mt1();
  render::Renderer r(cam, tf);
  std::ofstream dump(path, std::ios::binary);
  for (int i = 0; i < 8; ++i) {
    render::RenderRequest req;
    req.target_from_body = moire::test::pose_from(0.01 * i, 0.0, -0.7, 1.0, -1.0, 30.0 + i);
    req.seed = 40 + static_cast<std::uint64_t>(i);
    const auto f = r.render(req);
    dump.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
  }
  return path;
}

void soak(std::uint64_t loops) {
  const std::string dump = make_small_dump();
  ReplayOptions o;
  o.dump_path = dump;
  o.camera_path = std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-moire.toml";
  o.target_path = std::string(DECKHAND_SOURCE_DIR) + "/config/targets/mt1.toml";
  o.size = std::make_pair(160, 120);
  o.pixel_format = PixelFormat::kYuyv;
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
  soak(2'500);  // 20,000 frames
}

TEST(ReplaySoak, MillionFrames) {
  soak(125'000);  // 1,000,000 frames
}

}  // namespace
}  // namespace deckhand::replay
