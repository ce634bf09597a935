#include <gtest/gtest.h>

#include "config/daemon_config.h"

namespace deckhand {
namespace {

TEST(DaemonConfig, ShippedExampleLoads) {
  const DaemonConfig c = load_daemon_config(DECKHAND_SOURCE_DIR "/config/deckhand.toml");
  EXPECT_TRUE(c.realtime.lock_memory);
  EXPECT_EQ(c.thread(ThreadRole::kPpm).priority, 80);
  EXPECT_EQ(c.thread(ThreadRole::kVision).stack_bytes, 512u * 1024);
  // The PPM emitter outranks everything else (its deadline is the hardest).
  for (ThreadRole r : kAllThreadRoles) {
    if (r != ThreadRole::kPpm) {
      EXPECT_LT(c.thread(r).priority, c.thread(ThreadRole::kPpm).priority);
    }
  }
}

TEST(DaemonConfig, TypoInThreadSectionIsRejected) {
  TomlDocument doc = TomlDocument::parse("[threads.vision]\nprioity = 40\n", "d.toml");
  TableReader r = doc.root();
  try {
    read_daemon_config(r);
    FAIL() << "accepted a misspelt key";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("d.toml:2:1: threads.vision.prioity: unknown key"),
              std::string::npos)
        << e.what();
  }
}

TEST(DaemonConfig, UnknownSectionIsRejected) {
  TomlDocument doc = TomlDocument::parse("[thread.vision]\npriority = 40\n", "d.toml");
  TableReader r = doc.root();
  EXPECT_THROW(read_daemon_config(r), ConfigError);
}

TEST(DaemonConfig, PriorityOutOfRange) {
  TomlDocument doc = TomlDocument::parse("[threads.ppm]\npriority = 120\n", "d.toml");
  TableReader r = doc.root();
  EXPECT_THROW(read_daemon_config(r), ConfigError);
}

}  // namespace
}  // namespace deckhand
