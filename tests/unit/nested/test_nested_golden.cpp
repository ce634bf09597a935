// The nested targets' frames are the same bytes on every architecture (test_nested runs on
// the cross flavours; the renderer's own golden frames are in test_render, these add the nested
// shaders). Recorded on x86-64.
#include <gtest/gtest.h>

#include <random>

#include "tests/unit/nested/nested_scenes.h"

namespace deckhand::nested::test {
namespace {

std::uint64_t fnv1a_bytes(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint8_t b : bytes) {
    h = (h ^ b) * 1099511628211ull;
  }
  return h;
}

TEST(NestedRender, GoldenFramesOnEveryArchitecture) {
  Rig m(Family::kMoire, Mode::kNested, nested_target(Family::kMoire));
  std::mt19937_64 rng(5);
  const Scene sm = landing_scene(rng, 0.22, SceneOptions{});
  m.renderer.render_into(sm.request, m.frame);
  Rig h(Family::kH, Mode::kNested, nested_target(Family::kH));
  const Scene sh = landing_scene(rng, 0.35, SceneOptions{});
  h.renderer.render_into(sh.request, h.frame);
  std::printf("golden: moire %llu, h %llu\n", static_cast<unsigned long long>(fnv1a_bytes(m.frame)),
              static_cast<unsigned long long>(fnv1a_bytes(h.frame)));
  EXPECT_EQ(fnv1a_bytes(m.frame), 13726904100378611047ull) << "MT-1N frame hash";
  EXPECT_EQ(fnv1a_bytes(h.frame), 2932979897142695091ull) << "H-1N frame hash";
}

}  // namespace
}  // namespace deckhand::nested::test
