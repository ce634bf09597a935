#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "core/frame_handoff.h"
#include "core/frame_pool.h"
#include "core/spsc_ring.h"

namespace deckhand {
namespace {

FrameRef claim_and_lend(FramePool& pool, std::uint64_t seq) {
  auto idx = pool.try_claim();
  EXPECT_TRUE(idx.has_value());
  auto& info = pool.writable_info(*idx);
  info.sequence = seq;
  info.width = 4;
  info.height = 2;
  info.stride_bytes = 4;
  info.used_bytes = 8;
  pool.writable(*idx)[0] = static_cast<std::uint8_t>(seq);
  return pool.lend(*idx);
}

TEST(FramePool, BufferReturnsWhenLastReferenceGoes) {
  FramePool pool(2, 8);
  FrameRef a = claim_and_lend(pool, 1);
  FrameRef b = claim_and_lend(pool, 2);
  EXPECT_FALSE(pool.try_claim().has_value());  // both lent: the owner must drop a frame
  FrameRef a2 = a;                             // a second stage holds frame 1 too
  a.reset();
  EXPECT_FALSE(pool.try_claim().has_value());  // still referenced by a2
  std::vector<std::uint32_t> returned;
  a2.reset();
  EXPECT_EQ(pool.reclaim([&](std::uint32_t i) { returned.push_back(i); }), 1u);
  ASSERT_EQ(returned.size(), 1u);
  auto again = pool.try_claim();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(*again, returned[0]);
  EXPECT_EQ(b.info().sequence, 2u);
  EXPECT_EQ(b.bytes()[0], 2);
  EXPECT_EQ(b.view().width, 4);
}

// held_count is the shutdown leak check: a buffer counts while any FrameRef points at it, not
// until the owner reclaims it.
TEST(FramePool, HeldCountFollowsReferencesNotOwnerState) {
  FramePool pool(3, 8);
  EXPECT_EQ(pool.held_count(), 0u);
  FrameRef a = claim_and_lend(pool, 1);
  FrameRef b = claim_and_lend(pool, 2);
  FrameRef b2 = b;
  EXPECT_EQ(pool.held_count(), 2u);
  b.reset();
  EXPECT_EQ(pool.held_count(), 2u) << "b2 still holds frame 2";
  b2.reset();
  EXPECT_EQ(pool.held_count(), 1u);
  EXPECT_EQ(pool.lent_count(), 2u) << "not reclaimed yet, but no longer held";
  a.reset();
  EXPECT_EQ(pool.held_count(), 0u);
}

TEST(FramePool, AdoptedMemoryIsNotCopied) {
  std::vector<std::uint8_t> a(16, 1), b(16, 2);
  FramePool pool({std::span<std::uint8_t>(a), std::span<std::uint8_t>(b)});
  pool.mark_external(0);
  pool.mark_external(1);
  EXPECT_FALSE(pool.try_claim().has_value());  // both "in the kernel"
  pool.writable_info(1).used_bytes = 16;
  FrameRef r = pool.lend(1);
  EXPECT_EQ(r.bytes().data(), b.data());
  r.reset();
  std::vector<std::uint32_t> requeued;
  pool.reclaim([&](std::uint32_t i) {
    requeued.push_back(i);
    pool.mark_external(i);  // what the V4L2 driver does after VIDIOC_QBUF
  });
  ASSERT_EQ(requeued, std::vector<std::uint32_t>{1});
  EXPECT_FALSE(pool.try_claim().has_value());
}

// Frames cross to a consumer thread, which drops them; the owner keeps reclaiming. Nothing is
// lost or leaked, and the data a consumer sees is what the owner wrote before lending.
TEST(FramePool, CrossThreadReleaseNeverLeaks) {
  FramePool pool(4, 64);
  static SpscRing<FrameRef, 8> queue;
  constexpr std::uint64_t kFrames = 200'000;
  std::atomic<std::uint64_t> bad{0};
  std::thread consumer([&] {
    std::uint64_t seen = 0;
    while (seen < kFrames) {
      FrameRef f;
      if (!queue.try_pop(f)) {
        std::this_thread::yield();
      } else {
        if (f.bytes()[0] != static_cast<std::uint8_t>(f.info().sequence)) {
          bad.fetch_add(1);
        }
        ++seen;
      }
    }
  });
  std::uint64_t sent = 0, dropped = 0;
  while (sent < kFrames) {
    auto idx = pool.try_claim();
    if (!idx) {
      ++dropped;
      std::this_thread::yield();
      continue;
    }
    pool.writable(*idx)[0] = static_cast<std::uint8_t>(sent);
    pool.writable_info(*idx).sequence = sent;
    pool.writable_info(*idx).used_bytes = 64;
    FrameRef f = pool.lend(*idx);
    while (!queue.try_push(std::move(f))) {
    }
    ++sent;
  }
  consumer.join();
  pool.reclaim([](std::uint32_t) {});
  EXPECT_EQ(bad.load(), 0u);
  EXPECT_EQ(pool.lent_count(), 0u);
}

// The camera → vision hand-over: the consumer gets the newest frame offered, an untaken frame
// goes back to its pool the moment a newer one displaces it, and nothing is held afterwards.
TEST(FrameHandoff, NewestWinsAndADisplacedFrameGoesBackAtOnce) {
  FramePool pool(4, 8);
  FrameHandoff handoff;
  FrameRef out;
  EXPECT_FALSE(handoff.take(out));
  EXPECT_FALSE(handoff.offer(claim_and_lend(pool, 1)));
  EXPECT_EQ(pool.held_count(), 1u);
  EXPECT_TRUE(handoff.offer(claim_and_lend(pool, 2))) << "frame 1 was never taken";
  EXPECT_EQ(pool.held_count(), 1u) << "frame 1 must be back, not parked in the hand-over";
  ASSERT_TRUE(handoff.take(out));
  EXPECT_EQ(out.info().sequence, 2u);
  EXPECT_FALSE(handoff.take(out)) << "nothing new since";
  EXPECT_EQ(out.info().sequence, 2u) << "a failed take leaves the frame in hand alone";
  EXPECT_FALSE(handoff.offer(claim_and_lend(pool, 3))) << "frame 2 was taken: nothing displaced";
  EXPECT_EQ(pool.held_count(), 2u);  // 2 in hand, 3 waiting
  out.reset();
  handoff.release_all();
  EXPECT_EQ(pool.held_count(), 0u);
}

// Two threads: a producer and a consumer that is, now and then, two frames behind on purpose
// (not by relying on relative speed, which differs under qemu-user or a sanitizer). Every frame
// is either taken (in increasing order, none twice) or reported displaced; the pool never runs
// dry; nothing leaks (TSan-clean).
TEST(FrameHandoff, SlowConsumerSeesIncreasingFramesAndEveryFrameIsAccountedFor) {
  constexpr std::uint64_t kFrames = 20000;
  FramePool pool(3, 8);  // one being written, one waiting, one being processed
  FrameHandoff handoff;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> offered{0};
  std::uint64_t displaced = 0;
  std::uint64_t dry_at = 0;
  std::thread producer([&] {
    for (std::uint64_t seq = 1; seq <= kFrames; ++seq) {
      pool.reclaim([](std::uint32_t) {});
      auto idx = pool.try_claim();
      if (!idx) {
        dry_at = seq;
        break;
      }
      pool.writable_info(*idx).sequence = seq;
      displaced += handoff.offer(pool.lend(*idx)) ? 1 : 0;
      offered.store(seq, std::memory_order_release);
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t taken = 0;
  std::uint64_t last = 0;
  bool ordered = true;
  FrameRef frame;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    if (handoff.take(frame)) {
      ordered = ordered && frame.info().sequence > last;
      last = frame.info().sequence;
      ++taken;
      if (taken % 64 == 0) {  // fall behind: two newer frames arrive while this one is held
        while (offered.load(std::memory_order_acquire) < last + 2 &&
               !done.load(std::memory_order_acquire)) {
          std::this_thread::yield();
        }
      }
      frame.reset();
    } else if (finished) {
      break;
    }
  }
  producer.join();
  ASSERT_EQ(dry_at, 0u) << "the pool ran dry at frame " << dry_at;
  EXPECT_TRUE(ordered);
  EXPECT_EQ(last, kFrames) << "the last frame offered must be the last one taken";
  EXPECT_EQ(taken + displaced, kFrames);
  EXPECT_GT(displaced, 0u) << "the consumer was never behind: the test did not test much";
  handoff.release_all();
  EXPECT_EQ(pool.held_count(), 0u);
}

}  // namespace
}  // namespace deckhand
