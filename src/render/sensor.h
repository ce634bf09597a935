#pragma once
// The camera's photometric chain after the optics have formed a linear image: Gaussian PSF,
// ADC, gamma encoding, shot and read noise, 8-bit quantisation, pixel format.
//
// Model (docs/render.md): the linear image is in units of full scale (1.0 = full well at unit
// exposure gain). A 12-bit ADC quantises it (clipping above full scale counts as saturation);
// the ISP's gamma curve maps the 12-bit value to 8-bit DN through a table. Noise is Gaussian
// with σ² = read² + (shot σ carried through the gamma curve's slope)², in output DN, so
// `read_noise_dn` is exactly the σ one measures in a dark flat area of the output and shot
// noise follows full_well_e. Linearising the curve for the shot term is exact to first order;
// it only matters within a few DN of black on gamma-encoded cameras.
//
// Thread-bound (owns scratch buffers and tables).
#include <cstdint>
#include <span>
#include <vector>

#include "core/image.h"
#include "geometry/camera_file.h"
#include "render/random.h"

namespace deckhand::render {

class SensorChain {
 public:
  static constexpr int kAdcLevels = 4096;

  SensorChain(const SensorModel& sensor, int width, int height);

  // In-place separable Gaussian blur of one plane (width × height floats), edges clamped.
  void blur(std::span<float> plane) noexcept;

  // Encodes `planes` (1 plane: GREY; 3 planes R, G, B otherwise) scaled by `gain` into `out`
  // (frame_bytes(format, width, height)). Returns the number of clipped pixel channels.
  std::uint32_t encode(std::span<const float> planes, int channels, double gain, PixelFormat format,
                       bool noise, GaussianSampler& gauss, std::span<std::uint8_t> out) noexcept;

  // Encoded DN (before rounding) of a linear value and the inverse (for the nominal grey
  // levels of the H scene). Reentrant.
  double encode_value(double linear) const noexcept;
  double linear_from_dn(double dn) const noexcept;
  int psf_radius() const noexcept { return radius_; }
  // The ADC level (0 … kAdcLevels − 1) → output DN (unrounded) and → noise σ in DN tables that
  // encode() uses: the loop renderer (loop_renderer.h) encodes with the same curve and noise.
  const float* dn_of_level() const noexcept { return enc_.data(); }
  const float* sigma_of_level() const noexcept { return sigma_.data(); }

  // The ADC: a linear value × scale (gain × (kAdcLevels − 1)) rounded to the nearest level and
  // clipped at full scale; a clipped value adds one to `clipped`.
  static int adc_level(float v, float scale, std::uint32_t& clipped) noexcept {
    float level_f = v * scale + 0.5f;
    level_f = level_f > 0.0f ? level_f : 0.0f;
    const bool clip = level_f >= static_cast<float>(kAdcLevels);
    clipped += clip ? 1u : 0u;
    return clip ? kAdcLevels - 1 : static_cast<int>(level_f);
  }

 private:
  SensorModel sensor_;
  int width_, height_;
  int radius_ = 0;
  std::vector<float> kernel_;
  std::vector<float> scratch_;       // one plane
  std::vector<float> enc_;           // ADC level → output DN (unrounded)
  std::vector<float> sigma_;         // ADC level → noise σ in output DN
  std::vector<float> noise_;         // scratch: one row's N(0,1) samples
  std::vector<std::uint8_t> codes_;  // scratch: 8-bit codes of one row
};

// BT.601 limited range (Y 16–235, Cb/Cr 16–240), ITU integer coefficients ×256; chroma of a
// YUYV pair from the sum of the two pixels. Reentrant.
inline std::uint8_t bt601_y(int r, int g, int b) noexcept {
  return static_cast<std::uint8_t>(((66 * r + 129 * g + 25 * b + 128) >> 8) + 16);
}
inline std::uint8_t bt601_u_pair(int r2, int g2, int b2) noexcept {  // sums of two pixels
  return static_cast<std::uint8_t>(((-38 * r2 - 74 * g2 + 112 * b2 + 256) >> 9) + 128);
}
inline std::uint8_t bt601_v_pair(int r2, int g2, int b2) noexcept {
  return static_cast<std::uint8_t>(((112 * r2 - 94 * g2 - 18 * b2 + 256) >> 9) + 128);
}

// An 8-bit code: DN rounded half up and clamped to 0..255 (the +256 keeps the truncation a
// floor). Reentrant.
inline std::uint8_t code_of_dn(float dn) noexcept {
  int q = static_cast<int>(dn + 256.5f) - 256;
  q = q < 0 ? 0 : (q > 255 ? 255 : q);
  return static_cast<std::uint8_t>(q);
}

// A row of `width` (even) RGB24 pixels as YUYV: Y per pixel, U and V from each pair's sums.
inline void yuyv_from_rgb(const std::uint8_t* rgb, int width, std::uint8_t* out) noexcept {
  for (int x = 0; x + 1 < width; x += 2) {
    const std::uint8_t* p = &rgb[static_cast<std::size_t>(x) * 3];
    const int r2 = p[0] + p[3], g2 = p[1] + p[4], b2 = p[2] + p[5];
    out[0] = bt601_y(p[0], p[1], p[2]);
    out[1] = bt601_u_pair(r2, g2, b2);
    out[2] = bt601_y(p[3], p[4], p[5]);
    out[3] = bt601_v_pair(r2, g2, b2);
    out += 4;
  }
}

}  // namespace deckhand::render
