// The Recorder on its own: files parse back with the replay readers, a blocked disk drops and
// counts exactly what does not fit (a FIFO nobody reads stands in for a stalled disk), and the
// producer side never allocates.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/alloc_counter.h"
#include "core/frame_pool.h"
#include "recording/recorder.h"
#include "replay/raw_dump.h"
#include "replay/sidecars.h"
#include "tests/support/files.h"

namespace deckhand::recording {
namespace {

namespace fs = std::filesystem;

std::string test_dir(const std::string& name) {
  const std::string d = std::string(DECKHAND_BINARY_DIR) + "/recording_test/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using deckhand::test::slurp;

std::vector<std::uint8_t> pattern(std::size_t n, int k) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = static_cast<std::uint8_t>((i * 7 + static_cast<std::size_t>(k) * 13) & 0xff);
  }
  return v;
}

TEST(Recorder, FilesParseBackWithTheReplayReaders) {
  const std::string dir = test_dir("roundtrip");
  RecorderSettings s;
  s.out_dir = dir;
  s.format = PixelFormat::kYuyv;
  s.width = 32;
  s.height = 24;
  s.config_text = "[camera]\ndevice = \"/dev/video0\"\n";
  const std::size_t fb = frame_bytes(s.format, s.width, s.height);
  std::vector<std::vector<std::uint8_t>> frames;
  {
    Recorder r(s);
    for (int k = 0; k < 10; ++k) {
      frames.push_back(pattern(fb, k));
      const ImageView v = make_view(frames.back(), s.format, s.width, s.height);
      // Sequence gaps are the camera's drops; the recorder keeps the numbers.
      ASSERT_TRUE(r.push_frame(v, static_cast<std::uint64_t>(k < 5 ? k : k + 2),
                               1'000'000 + 33'333'333LL * k));
      while (r.stats().frames_written < static_cast<std::uint64_t>(k + 1)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));  // no drops wanted here
      }
      RecorderImuSample imu;
      imu.t_ns = 1'000'000 + 33'333'333LL * k;
      imu.gyro_rad_s[0] = 0.01 * k;
      imu.gyro_rad_s[2] = -0.125;
      imu.accel_m_s2[2] = -9.80665;
      ASSERT_TRUE(r.push_imu(imu));
    }
    r.stop();
    const RecorderStats st = r.stats();
    EXPECT_EQ(st.frames_written, 10u);
    EXPECT_EQ(st.frames_dropped, 0u);
    EXPECT_EQ(st.imu_written, 10u);
    EXPECT_GE(st.syncs, 1u);  // at least the final one
    EXPECT_FALSE(r.error());
  }
  replay::RawDumpReader dump(dir + "/capture.raw", fb);
  ASSERT_FALSE(dump.error()) << dump.error()->text();
  ASSERT_EQ(dump.frame_count(), 10u);
  std::vector<std::uint8_t> buf(fb);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(dump.next(buf));
    EXPECT_EQ(buf, frames[static_cast<std::size_t>(k)]) << "frame " << k;
  }
  const replay::TimestampFile ts = replay::read_timestamps(dir + "/capture.raw.ts.csv");
  ASSERT_FALSE(ts.error) << ts.error->text();
  ASSERT_EQ(ts.rows.size(), 10u);
  EXPECT_EQ(ts.rows[5].frame, 7u);
  EXPECT_EQ(ts.rows[9].t_ns, 1'000'000 + 33'333'333LL * 9);
  const replay::ImuFile imu = replay::read_imu(dir + "/capture.raw.imu.csv");
  ASSERT_FALSE(imu.error) << imu.error->text();
  ASSERT_EQ(imu.samples.size(), 10u);
  EXPECT_DOUBLE_EQ(imu.samples[3].gyro_rad_s.x(), 0.03);
  EXPECT_DOUBLE_EQ(imu.samples[3].gyro_rad_s.z(), -0.125);
  EXPECT_DOUBLE_EQ(imu.samples[3].accel_m_s2.z(), -9.80665);
  EXPECT_EQ(slurp(dir + "/capture.raw.config.toml"), s.config_text);
}

// The dump is a FIFO that a reader opens but does not read yet: the writer blocks in its first
// frame's write, so exactly kFrameQueue frames fit in the ring and every further push is a
// counted drop. The producer side allocates nothing, on either entry point.
class BlockedDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    ASSERT_EQ(::mkfifo((dir_ + "/capture.raw").c_str(), 0600), 0);
    reader_ = std::thread([this] {
      const int fd = ::open((dir_ + "/capture.raw").c_str(), O_RDONLY);
      while (!drain_.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      char buf[65536];
      for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) {
        received_ += static_cast<std::uint64_t>(n);
      }
      ::close(fd);
    });
    s_.out_dir = dir_;
    s_.format = PixelFormat::kGrey;
    s_.width = 320;  // 76,800 bytes: more than a pipe holds, so the first write blocks
    s_.height = 240;
  }
  void TearDown() override {
    drain_ = true;
    if (reader_.joinable()) {
      reader_.join();
    }
  }
  std::string dir_;
  RecorderSettings s_;
  std::thread reader_;
  std::atomic<bool> drain_{false};
  std::uint64_t received_ = 0;
};

TEST_F(BlockedDisk, FrameRefPushesDropAndCountWithoutAllocating) {
  constexpr int kPushes = 40;
  FramePool pool(kPushes, frame_bytes(s_.format, s_.width, s_.height));
  std::vector<FrameRef> refs;
  for (int k = 0; k < kPushes; ++k) {
    const std::uint32_t i = *pool.try_claim();
    FrameInfo& info = pool.writable_info(i);
    info.width = s_.width;
    info.height = s_.height;
    info.format = s_.format;
    info.stride_bytes = static_cast<std::size_t>(s_.width);
    info.used_bytes = pool.writable(i).size();
    info.sequence = static_cast<std::uint64_t>(k);
    info.t_capture_ns = 1000 + k;
    std::fill(pool.writable(i).begin(), pool.writable(i).end(), static_cast<std::uint8_t>(k));
    refs.push_back(pool.lend(i));
  }
  Recorder r(s_);  // returns once the reader has opened the FIFO
  int accepted = 0;
  {
    AllocationScope scope;
    for (const FrameRef& f : refs) {
      accepted += r.push_frame(f) ? 1 : 0;
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(accepted, static_cast<int>(Recorder::kFrameQueue));
  EXPECT_EQ(r.stats().frames_dropped, kPushes - Recorder::kFrameQueue);
  refs.clear();  // the recorder's references alone keep the accepted buffers lent
  EXPECT_EQ(pool.reclaim([](std::uint32_t) {}), kPushes - Recorder::kFrameQueue);
  EXPECT_EQ(pool.lent_count(), Recorder::kFrameQueue);
  drain_ = true;
  r.stop();
  EXPECT_EQ(r.stats().frames_written, Recorder::kFrameQueue);
  EXPECT_EQ(pool.reclaim([](std::uint32_t) {}), Recorder::kFrameQueue);
  EXPECT_EQ(pool.lent_count(), 0u) << "written frames go back to the pool";
  reader_.join();
  EXPECT_EQ(received_, Recorder::kFrameQueue * frame_bytes(s_.format, s_.width, s_.height));
  const replay::TimestampFile ts = replay::read_timestamps(dir_ + "/capture.raw.ts.csv");
  ASSERT_FALSE(ts.error) << ts.error->text();
  ASSERT_EQ(ts.rows.size(), Recorder::kFrameQueue);
  EXPECT_EQ(ts.rows.back().frame, Recorder::kFrameQueue - 1);  // the first ones were kept
}

TEST_F(BlockedDisk, CopiedFramesAndImuDropAndCountWithoutAllocating) {
  s_.copy_buffers = 4;
  const auto img = pattern(frame_bytes(s_.format, s_.width, s_.height), 3);
  const ImageView v = make_view(img, s_.format, s_.width, s_.height);
  Recorder r(s_);
  int accepted = 0, imu_accepted = 0;
  {
    AllocationScope scope;
    for (int k = 0; k < 20; ++k) {
      accepted += r.push_frame(v, static_cast<std::uint64_t>(k), k) ? 1 : 0;
    }
    // Let the writer reach the first frame's write (where it blocks) before the IMU pushes.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    RecorderImuSample imu;
    for (std::size_t k = 0; k < Recorder::kImuQueue + 100; ++k) {
      imu.t_ns = static_cast<std::int64_t>(k);
      imu_accepted += r.push_imu(imu) ? 1 : 0;
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(accepted, 4);  // the four copy buffers; the writer holds one while blocked
  EXPECT_EQ(r.stats().frames_dropped, 16u);
  // The writer drains IMU samples only between frames, and it is blocked in the first one.
  EXPECT_EQ(imu_accepted, static_cast<int>(Recorder::kImuQueue));
  EXPECT_EQ(r.stats().imu_dropped, 100u);
  drain_ = true;
  r.stop();
  EXPECT_EQ(r.stats().frames_written, 4u);
  EXPECT_EQ(r.stats().imu_written, Recorder::kImuQueue);
  const replay::ImuFile imu = replay::read_imu(dir_ + "/capture.raw.imu.csv");
  ASSERT_FALSE(imu.error) << imu.error->text();
  EXPECT_EQ(imu.samples.size(), Recorder::kImuQueue);
}

TEST(Recorder, RejectsFramesOfAnotherSizeOrFormat) {
  const std::string dir = test_dir("reject");
  RecorderSettings s;
  s.out_dir = dir;
  s.width = 32;
  s.height = 24;
  Recorder r(s);
  const auto img = pattern(32 * 24 * 2, 0);
  EXPECT_FALSE(r.push_frame(make_view(img, PixelFormat::kYuyv, 32, 24), 0, 0));
  EXPECT_FALSE(r.push_frame(make_view(img, PixelFormat::kGrey, 64, 24), 1, 1));
  EXPECT_FALSE(r.push_frame(FrameRef{}));
  r.stop();
  EXPECT_EQ(r.stats().frames_rejected, 3u);
  EXPECT_EQ(r.stats().frames_written, 0u);
}

TEST(Recorder, UnwritableDirectoryIsAnErrorNamingIt) {
  const std::string dir = test_dir("unwritable");
  const std::string file = dir + "/not_a_dir";
  std::ofstream(file) << "x";
  RecorderSettings s;
  s.out_dir = file;
  s.width = 16;
  s.height = 16;
  try {
    Recorder r(s);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deckhand::recording
