// The codec against independent peers: can-utils' log2long reads our frames from a candump -L
// log, and a Python decoder/encoder written from the specification on top of python3-can's
// CanutilsLogReader/Writer checks our transfers (CRC with the published signatures) and makes
// transfers for us to decode.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dronecan/candump_log.h"
#include "dronecan/messages.h"
#include "dronecan/node.h"
#include "dronecan/transfer.h"

namespace deckhand::dronecan {
namespace {

const std::string kPeer = DECKHAND_SOURCE_DIR "/tests/unit/dronecan/dronecan_peer.py";

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) {
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) {
    out.append(buf, n);
  }
  ::pclose(p);
  return out;
}

void require_tools() {
  for (const char* tool : {"/usr/bin/python3", "/usr/bin/log2long"}) {
    ASSERT_TRUE(std::filesystem::exists(tool))
        << tool << " missing: install the packages in tools/deps/links.txt";
  }
  // Importing python-can takes seconds on a loaded machine: ask once per process.
  static const std::string have_can = run("/usr/bin/python3 -c 'import can; print(1)'");
  ASSERT_EQ(have_can, "1\n") << "python3-can missing: install the packages in tools/deps/links.txt";
}

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("deckhand-") + std::to_string(::getpid()) + "-" + name))
      .string();
}

std::vector<CanFrame> our_log(const std::string& path) {
  std::vector<CanFrame> frames;
  DroneCanNode node(CanConfig{}, 0);
  node.set_health({false, true, false, false});
  CanFrame tx[4];
  for (int s = 0; s < 3; ++s) {
    const std::size_t n = node.poll_tx(static_cast<std::int64_t>(s) * 1'000'000'000, tx);
    frames.insert(frames.end(), tx, tx + n);
  }
  for (std::uint8_t tid = 0; tid < 3; ++tid) {
    RangeMeasurement m;
    m.sensor_id = 5;
    m.reading = RangeReading::kValidRange;
    m.sensor_type = RangeSensorType::kLidar;
    m.range_m = 0.5 + tid;
    m.field_of_view_rad = 0.125;
    m.timestamp_usec = 1000 + tid;
    m.orientation_defined = true;
    m.beam_pitch_rad = -1.5707963267948966;
    std::uint8_t payload[kRangeMeasurementBytes];
    encode_range_measurement(m, payload);
    CanFrame f[kMaxFramesPerTransfer];
    const std::size_t n = encode_message_transfer({20, kRangeMeasurementId, 77},
                                                  kRangeMeasurementSignature, tid, payload, f);
    frames.insert(frames.end(), f, f + n);
  }
  std::ofstream log(path);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    log << format_candump_line(frames[i], 100.0 + 0.001 * static_cast<double>(i), "vcan0") << "\n";
  }
  return frames;
}

TEST(DroneCanPeer, Log2longReadsOurFramesBackByteForByte) {
  require_tools();
  const std::string path = temp_path("ours.log");
  const auto frames = our_log(path);
  std::istringstream lines(run("/usr/bin/log2long < " + path));
  std::string line;
  std::size_t k = 0;
  while (std::getline(lines, line)) {
    // "(100.000000)  vcan0  0C0155A2A   [8]  04 03 ...   'ascii'"
    std::istringstream in(line);
    std::string ts, iface, id, dlc;
    in >> ts >> iface >> id >> dlc;
    ASSERT_LT(k, frames.size());
    EXPECT_EQ(std::stoul(id, nullptr, 16), frames[k].id) << line;
    EXPECT_EQ(dlc, "[" + std::to_string(frames[k].len) + "]") << line;
    for (std::size_t b = 0; b < frames[k].len; ++b) {
      std::string byte;
      in >> byte;
      EXPECT_EQ(std::stoul(byte, nullptr, 16), frames[k].data[b]) << line;
    }
    ++k;
  }
  EXPECT_EQ(k, frames.size());
  std::filesystem::remove(path);
}

TEST(DroneCanPeer, PythonCanPeerDecodesOurTransfers) {
  require_tools();
  const std::string path = temp_path("ours2.log");
  our_log(path);
  const std::string out = run("/usr/bin/python3 " + kPeer + " decode " + path);
  const std::string expected =
      "node_status src=42 tid=0 uptime=0 health=1 mode=0 sub_mode=0 vendor=0\n"
      "node_status src=42 tid=1 uptime=1 health=1 mode=0 sub_mode=0 vendor=0\n"
      "node_status src=42 tid=2 uptime=2 health=1 mode=0 sub_mode=0 vendor=0\n"
      "range src=77 tid=0 usec=1000 sensor_id=5 roll=0 pitch=-8 yaw=0 defined=1 fov=0.125 type=2 "
      "reading=1 range=0.5\n"
      "range src=77 tid=1 usec=1001 sensor_id=5 roll=0 pitch=-8 yaw=0 defined=1 fov=0.125 type=2 "
      "reading=1 range=1.5\n"
      "range src=77 tid=2 usec=1002 sensor_id=5 roll=0 pitch=-8 yaw=0 defined=1 fov=0.125 type=2 "
      "reading=1 range=2.5\n";
  EXPECT_EQ(out, expected);
  std::filesystem::remove(path);
}

TEST(DroneCanPeer, WeDecodeThePeersTransfers) {
  require_tools();
  const std::string path = temp_path("peer.log");
  run("/usr/bin/python3 " + kPeer + " encode-range " + path + " 9 3 2.25 4");
  std::ifstream log(path);
  ASSERT_TRUE(log) << path;
  DroneCanNode node(CanConfig{}, 0);
  std::string line;
  int lineno = 0;
  int got = 0;
  RangeMeasurement m;
  while (std::getline(log, line)) {
    ++lineno;
    std::string err;
    auto f = parse_candump_line(line, err);
    ASSERT_TRUE(f) << path << ":" << lineno << ": " << err;
    got += node.on_frame(*f, m) ? 1 : 0;
  }
  ASSERT_EQ(got, 1);
  EXPECT_EQ(m.source_node_id, 9);
  EXPECT_EQ(m.sensor_id, 4);
  EXPECT_DOUBLE_EQ(m.range_m, 2.25);
  EXPECT_EQ(m.timestamp_usec, 123456789u);
  EXPECT_NEAR(m.beam_pitch_rad, -6 / kCoarseAngleMultiplier, 1e-12);
  EXPECT_NEAR(m.field_of_view_rad, 0.05, 1e-4);
  EXPECT_EQ(m.sensor_type, RangeSensorType::kLidar);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace deckhand::dronecan
