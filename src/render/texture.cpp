#include "render/texture.h"

#include "render/random.h"

namespace deckhand::render {
namespace {

float lattice_value(std::uint64_t seed, int octave, int lx, int ly) noexcept {
  const std::uint64_t key = seed ^ (static_cast<std::uint64_t>(octave) << 56) ^
                            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ly)) << 28) ^
                            static_cast<std::uint64_t>(static_cast<std::uint32_t>(lx));
  return static_cast<float>(mix64(mix64(key)) >> 40) * 0x1.0p-24f;
}

float smooth(float t) noexcept {
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace

TextureTile::TextureTile() : texels_(static_cast<std::size_t>(kSize) * kSize) {
  regenerate(1);
}

void TextureTile::regenerate(std::uint64_t seed) noexcept {
  seed_ = seed;
  // Octaves of value noise: cells of 32, 8 and 2 texels (16 cm, 4 cm, 1 cm), periodic over the
  // tile so it wraps without a seam.
  constexpr int kCells[3] = {32, 8, 2};
  constexpr float kAmplitude[3] = {0.45f, 0.33f, 0.22f};
  for (float& t : texels_) {
    t = 0.0f;
  }
  for (int o = 0; o < 3; ++o) {
    const int cell = kCells[o];
    const int lattice = kSize / cell;
    const float inv = 1.0f / static_cast<float>(cell);
    for (int y = 0; y < kSize; ++y) {
      const int ly = y / cell;
      const float ty = smooth(static_cast<float>(y - ly * cell) * inv);
      const int ly1 = (ly + 1) % lattice;
      for (int x = 0; x < kSize; ++x) {
        const int lx = x / cell;
        const float tx = smooth(static_cast<float>(x - lx * cell) * inv);
        const int lx1 = (lx + 1) % lattice;
        const float v00 = lattice_value(seed, o, lx, ly), v10 = lattice_value(seed, o, lx1, ly);
        const float v01 = lattice_value(seed, o, lx, ly1), v11 = lattice_value(seed, o, lx1, ly1);
        const float top = v00 + tx * (v10 - v00);
        const float bottom = v01 + tx * (v11 - v01);
        texels_[static_cast<std::size_t>(y) * kSize + static_cast<std::size_t>(x)] +=
            kAmplitude[o] * (top + ty * (bottom - top));
      }
    }
  }
}

}  // namespace deckhand::render
