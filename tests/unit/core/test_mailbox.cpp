#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/mailbox.h"

namespace deckhand {
namespace {

TEST(Mailbox, ReaderSeesNewestValueAndFreshness) {
  Mailbox<int> box(7);
  EXPECT_FALSE(box.refresh());
  EXPECT_EQ(box.latest(), 7);
  box.publish(1);
  box.publish(2);
  box.publish(3);
  EXPECT_TRUE(box.refresh());
  EXPECT_EQ(box.latest(), 3);  // intermediate values are overwritten: newest wins
  EXPECT_FALSE(box.refresh());
  EXPECT_EQ(box.latest(), 3);
  EXPECT_EQ(box.published(), 3u);
}

TEST(Mailbox, WritableInPlace) {
  Mailbox<std::array<int, 4>> box;
  box.writable() = {1, 2, 3, 4};
  box.publish_written();
  std::array<int, 4> out{};
  EXPECT_TRUE(box.read(out));
  EXPECT_EQ(out[3], 4);
}

// A 1 KiB snapshot whose words all carry the same sequence number: a torn read would mix two.
TEST(Mailbox, NoTornReadsUnderConcurrency) {
  struct Big {
    std::uint64_t words[128];
  };
  static Mailbox<Big> box;
  std::atomic<bool> done{false};
#if defined(__SANITIZE_THREAD__)
  constexpr std::uint64_t kPublishes = 200'000;
#else
  constexpr std::uint64_t kPublishes = 2'000'000;
#endif
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kPublishes; ++i) {
      Big& b = box.writable();
      for (auto& w : b.words) {
        w = i;
      }
      box.publish_written();
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t torn = 0, backwards = 0, fresh = 0, last = 0;
  while (!done.load(std::memory_order_acquire)) {
    if (box.refresh()) {
      ++fresh;
    }
    const Big& b = box.latest();
    for (const auto w : b.words) {
      torn += w != b.words[0];
    }
    backwards += b.words[0] < last;
    last = b.words[0];
  }
  writer.join();
  box.refresh();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(fresh, 0u);
  EXPECT_EQ(box.latest().words[0], kPublishes);  // the final value is never lost
}

}  // namespace
}  // namespace deckhand
