// Replaying a recording reproduces the estimator's output bit for bit: rendered frames are
// written once directly as a SPEC §5 dump and once through the Recorder (by ImageView, as the
// capture thread would hand them over); both dumps and both replays' CSVs must be identical.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "recording/recorder.h"
#include "replay/replay_runner.h"
#include "tests/support/files.h"
#include "tests/unit/moire/moire_scenes.h"

namespace deckhand::recording {
namespace {

namespace fs = std::filesystem;

using deckhand::test::slurp;

std::string rec_path(const RecorderSettings& s) {
  return s.out_dir + "/" + s.name;
}

TEST(RecordReplay, ReplayOfARecordingIsBitExact) {
  const std::string dir = std::string(DECKHAND_BINARY_DIR) + "/recording_test/bitexact";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CameraFile cam = moire::test::cam_moire(PixelFormat::kYuyv);
  const TargetFile tf = moire::test::mt1();
  render::Renderer renderer(cam, tf);
  RecorderSettings s;
  s.out_dir = dir + "/rec";
  s.format = cam.model.pixel_format();
  s.width = cam.model.width();
  s.height = cam.model.height();
  s.config_text = "# replayed with the test's camera and target files\n";
  constexpr int kFrames = 6;
  {
    std::ofstream dump(dir + "/orig.raw", std::ios::binary);
    std::ofstream ts(dir + "/orig.raw.ts.csv");
    ts << "frame,t_ns\n";
    Recorder rec(s);
    for (int i = 0; i < kFrames; ++i) {
      render::RenderRequest req;
      req.target_from_body = moire::test::pose_from(0.012 * i - 0.02, -0.005 * i, -0.6 + 0.015 * i,
                                                    1.0 + 0.4 * i, -2.0, 45.0 + 3 * i);
      req.seed = 900 + static_cast<std::uint64_t>(i);
      const std::vector<std::uint8_t> f = renderer.render(req);
      const auto seq = static_cast<std::uint64_t>(i < 2 ? i : i + 1);  // frame 2 "dropped"
      const std::int64_t t_ns = 5'000'000'000LL + 33'333'333LL * static_cast<std::int64_t>(seq);
      dump.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
      ts << seq << "," << t_ns << "\n";
      ASSERT_TRUE(rec.push_frame(make_view(f, s.format, s.width, s.height), seq, t_ns));
      // The renderer reuses nothing, but the copy buffers are few: wait rather than drop here.
      while (rec.stats().frames_written < static_cast<std::uint64_t>(i + 1)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    rec.stop();
    ASSERT_EQ(rec.stats().frames_dropped, 0u);
  }
  ASSERT_EQ(slurp(dir + "/orig.raw"), slurp(rec_path(s)));
  ASSERT_EQ(slurp(dir + "/orig.raw.ts.csv"), slurp(rec_path(s) + ".ts.csv"));

  auto run = [&](const std::string& dump, const std::string& out) {
    replay::ReplayOptions o;
    o.dump_path = dump;
    o.camera_path = std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-moire.toml";
    o.target_path = std::string(DECKHAND_SOURCE_DIR) + "/config/targets/mt1.toml";
    o.out_path = out;
    const replay::ReplaySummary sum = replay::run_replay(o);
    EXPECT_FALSE(sum.error) << sum.error->text();
    EXPECT_EQ(sum.frames_processed, static_cast<std::uint64_t>(kFrames));
    EXPECT_TRUE(sum.timestamps_from_file);
    return sum;
  };
  const replay::ReplaySummary a = run(dir + "/orig.raw", dir + "/orig.csv");
  const replay::ReplaySummary b = run(rec_path(s), dir + "/rec.csv");
  EXPECT_EQ(a.frames_ok, static_cast<std::uint64_t>(kFrames)) << "the scene must be measurable";
  EXPECT_EQ(b.imu_samples, 0u);  // an empty .imu.csv (header only) is a valid sidecar
  const std::string csv_a = slurp(dir + "/orig.csv");
  ASSERT_GT(csv_a.size(), 200u);
  EXPECT_EQ(csv_a, slurp(dir + "/rec.csv"));
}

}  // namespace
}  // namespace deckhand::recording
