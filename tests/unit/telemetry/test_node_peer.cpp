// node-mavlink encoded every message deckhand reads (node/encode_packets.mjs): deckhand's parser
// must find every packet (full, truncated, signed) and its decoder must give every field element
// at every offset the value node-mavlink put there. The comparison walks deckhand's own field
// visitors (mavlink_messages.h), so an offset, a type or a sign wrong in deckhand fails here.
// The packet and expectation files come from $DECKHAND_NODE_PACKETS(.txt); without them this
// fails (ctest runs the node encoder first, as a fixture).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "telemetry/mavlink.h"
#include "telemetry/mavlink_decode.h"
#include "telemetry/mavlink_parser.h"

namespace deckhand::telemetry {
namespace {

// Writes "offset type value" lines the way encode_packets.mjs does.
class FieldPrinter {
 public:
  void u8(std::size_t at, std::uint8_t v) { put(at, "uint8_t", std::to_string(v)); }
  void i8(std::size_t at, std::int8_t v) { put(at, "int8_t", std::to_string(v)); }
  void u16(std::size_t at, std::uint16_t v) { put(at, "uint16_t", std::to_string(v)); }
  void i16(std::size_t at, std::int16_t v) { put(at, "int16_t", std::to_string(v)); }
  void u32(std::size_t at, std::uint32_t v) { put(at, "uint32_t", std::to_string(v)); }
  void i32(std::size_t at, std::int32_t v) { put(at, "int32_t", std::to_string(v)); }
  void u64(std::size_t at, std::uint64_t v) { put(at, "uint64_t", std::to_string(v)); }
  void i64(std::size_t at, std::int64_t v) { put(at, "int64_t", std::to_string(v)); }
  void f32(std::size_t at, float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    put(at, "float", "f" + std::to_string(bits));
  }
  template <std::size_t N>
  void chars(std::size_t at, const std::array<char, N>& s) {
    for (std::size_t i = 0; i < N; ++i) {
      put(at + i, "char", std::to_string(static_cast<unsigned char>(s[i])));
    }
  }
  std::map<std::size_t, std::string> lines;

 private:
  void put(std::size_t at, const char* type, const std::string& v) {
    lines[at] = std::string(type) + " " + v;
  }
};

std::map<std::size_t, std::string> print(const Message& m) {
  FieldPrinter p;
  std::visit(
      [&](const auto& msg) {
        using M = std::decay_t<decltype(msg)>;
        if constexpr (!std::is_same_v<M, std::monostate>) {
          M copy = msg;
          copy.fields(p);
        }
      },
      m);
  return p.lines;
}

std::string env_or_fail() {
  const char* p = std::getenv("DECKHAND_NODE_PACKETS");
  return p != nullptr ? p : "";
}

TEST(NodePeer, EveryFieldNodeMavlinkEncodedDecodesIdentically) {
  const std::string bin = env_or_fail();
  ASSERT_FALSE(bin.empty()) << "DECKHAND_NODE_PACKETS not set (run through ctest: the node "
                               "encoder writes the packets first)";
  std::ifstream fb(bin, std::ios::binary);
  ASSERT_TRUE(fb) << bin << ": cannot open";
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(fb)),
                                        std::istreambuf_iterator<char>());
  std::ifstream ft(bin + ".txt");
  ASSERT_TRUE(ft) << bin << ".txt: cannot open";
  // packet → offset → "type value", and the field names for messages.
  std::map<int, std::map<std::size_t, std::string>> want;
  std::map<int, std::map<std::size_t, std::string>> names;
  std::map<int, std::string> headers;
  std::string line;
  while (std::getline(ft, line)) {
    std::istringstream ls(line);
    if (line.rfind("# ", 0) == 0) {
      int index = 0;
      std::string hash;
      ls >> hash >> index;
      headers[index] = line;
      continue;
    }
    int index = 0;
    std::size_t offset = 0;
    std::string type, value, name;
    ls >> index >> offset >> type >> value >> name;
    if (type == "uint8_t_mavlink_version") {
      type = "uint8_t";
    }
    want[index][offset] = type + " " + value;
    names[index][offset] = name;
  }
  ASSERT_GE(want.size(), 17u * 3u);

  MavlinkParser parser;
  std::vector<Frame> frames;
  std::vector<Message> decoded;
  std::vector<bool> signed_flags;
  parser.feed(bytes, [&](const Frame& f) {
    decoded.push_back(decode(f));
    signed_flags.push_back(f.is_signed);
  });
  EXPECT_EQ(parser.stats().crc_errors, 0u);
  EXPECT_EQ(parser.stats().unknown, 0u);
  EXPECT_EQ(parser.stats().skipped_bytes, 0u);
  ASSERT_EQ(decoded.size(), want.size()) << "packets found by deckhand's parser";
  std::size_t checked = 0;
  std::set<std::string> messages;
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    const int idx = static_cast<int>(i);
    ASSERT_FALSE(std::holds_alternative<std::monostate>(decoded[i])) << headers[idx];
    EXPECT_EQ(signed_flags[i], headers[idx].find(" signed") != std::string::npos) << headers[idx];
    const auto got = print(decoded[i]);
    EXPECT_EQ(got.size(), want[idx].size()) << headers[idx] << ": field elements";
    for (const auto& [offset, text] : want[idx]) {
      const auto it = got.find(offset);
      if (it == got.end()) {
        ADD_FAILURE() << headers[idx] << ": deckhand has no field at offset " << offset << " ("
                      << names[idx][offset] << ")";
        continue;
      }
      EXPECT_EQ(it->second, text) << headers[idx] << " " << names[idx][offset] << " at offset "
                                  << offset;
      ++checked;
    }
    messages.insert(headers[idx].substr(0, headers[idx].find(" full")));
  }
  std::printf("deckhand decoded %zu node-mavlink packets, %zu field elements identical\n",
              decoded.size(), checked);
}

}  // namespace
}  // namespace deckhand::telemetry
