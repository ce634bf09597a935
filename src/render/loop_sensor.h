#pragma once
// The loop renderer's sensor chain (loop_renderer.h), internal to it: sensor.cpp's encode
// (SensorChain's ADC, curve and noise σ per level, 8-bit codes, pixel format) for one tile of
// linear radiance at a time, in two stages.
//
// 1. Linear radiance → DN before rounding and the noise σ there: the ADC (12 bits, clipped at
//    full scale and counted), the camera's curve. A linear curve (γ = 1) is computed, four
//    pixels at a time; any other is looked up in the SensorChain's tables.
// 2. DN and σ → the 8-bit codes of a grey pixel row with shot + read noise, in the camera's
//    format. A YUYV camera's grey pixels (R = G = B before noise: everything but the lights)
//    get their luma and chroma noise at once — Y from the three channels' weighted noise, U
//    and V from the pair's — instead of three noisy channels each.
// Coloured tiles (the lights) go through the full per-channel path (encode_colour).
//
// Header-only: included by loop_renderer.cpp alone (its per-pixel compile options). Reads the
// SensorChain's tables; const and allocation-free after construction.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "geometry/camera_file.h"
#include "render/loop_optics.h"
#include "render/sensor.h"

namespace deckhand::render::loop {

class TileEncoder {
 public:
  TileEncoder(const SensorChain& sensor, const CameraFile& cam)
      : chain(sensor),
        W(cam.model.width()),
        C(cam.model.pixel_format() == PixelFormat::kGrey ? 1 : 3),
        format(cam.model.pixel_format()),
        linear_curve(cam.sensor.gamma == 1.0),
        read2(static_cast<float>(cam.sensor.read_noise_dn * cam.sensor.read_noise_dn)),
        shot_dn2(static_cast<float>(255.0 * 255.0 / cam.sensor.full_well_e)) {}

  // Row y's bytes from pixel x on.
  std::uint8_t* out_row(std::span<std::uint8_t> out, int x, int y) const noexcept {
    const std::size_t bpp = C == 1 ? 1 : (format == PixelFormat::kYuyv ? 2 : 3);
    return out.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(W) +
                         static_cast<std::size_t>(x)) *
                            bpp;
  }

  // Stage 1: n linear values at `gain` → DN and σ; clipped values add to `clipped`.
  void to_dn(const float* v, int n, double gain, float* __restrict dn, float* __restrict sg,
             std::uint32_t& clipped) const noexcept {
    std::uint32_t clip = 0;
    if (linear_curve) {
      const float g = static_cast<float>(gain);
      const float clip_at = (SensorChain::kAdcLevels - 0.5f) / (SensorChain::kAdcLevels - 1);
      const float x_min = 0.5f / (SensorChain::kAdcLevels - 1);
      for (int i = 0; i < n; ++i) {
        const float raw = v[i] * g;
        clip += raw >= clip_at ? 1u : 0u;
        const float x = std::min(std::max(raw, 0.0f), 1.0f);
        dn[i] = 255.0f * x;
        sg[i] = std::sqrt(read2 + shot_dn2 * std::max(x, x_min));
      }
    } else {
      const float scale =
          static_cast<float>(gain) * static_cast<float>(SensorChain::kAdcLevels - 1);
      const float* enc = chain.dn_of_level();
      const float* sig = chain.sigma_of_level();
      for (int i = 0; i < n; ++i) {
        const int level = SensorChain::adc_level(v[i], scale, clip);
        dn[i] = enc[level];
        sg[i] = sig[level];
      }
    }
    clipped += clip;
  }

  // Stage 2: one row of grey pixels; `nz` holds 3·kT samples for it.
  void grey_row(const float* __restrict dn, const float* __restrict sg, int tw, bool noisy,
                const float* __restrict nz, std::uint8_t* __restrict o) const noexcept {
    const float on = noisy ? 1.0f : 0.0f;
    if (C == 1 && tw == kT) {
      for (int i = 0; i < kT; ++i) {
        const int q = static_cast<int>(dn[i] + on * sg[i] * nz[i] + 256.5f) - 256;
        o[i] = static_cast<std::uint8_t>(std::min(std::max(q, 0), 255));
      }
      return;
    }
    if (C == 1 || format == PixelFormat::kRgb24) {
      for (int c = 0; c < C; ++c) {
        std::uint8_t codes[kT];
        const float* n = nz + c * kT;
        for (int i = 0; i < tw; ++i) {
          // Round half up and clamp to 0..255 (the +256 keeps the truncation a floor).
          const int q = static_cast<int>(dn[i] + on * sg[i] * n[i] + 256.5f) - 256;
          codes[i] = static_cast<std::uint8_t>(std::min(std::max(q, 0), 255));
        }
        for (int i = 0; i < tw; ++i) {
          o[i * C + c] = codes[i];
        }
      }
      return;
    }
    // BT.601 weights on three independent channel noises: luma 66, 129, 25 → √21622; a pair's
    // chroma −38, −74, 112 → √19464 and 112, −94, −18 → √21704 per unit σ of each pixel.
    const float ky = 147.0442f * on, ku = 139.5134f * on, kv = 147.3228f * on;
    const float* ny = nz;
    const float* nc = nz + kT;
    std::uint8_t yc[kT]{}, uv[kT]{};  // (zeroed: i686 GCC -O3 cannot see every slot written)
    // floor(q / 256) as a truncation of a positive number (the offset is taken off after).
    for (int i = 0; i < tw; ++i) {
      const int y = static_cast<int>((220.0f * dn[i] + ky * sg[i] * ny[i] + (128.0f + 65536.0f)) *
                                     (1.0f / 256.0f)) -
                    240;
      yc[i] = static_cast<std::uint8_t>(std::min(std::max(y, 16), 235));
    }
    for (int i = 0; i + 1 < tw; i += 2) {
      const float pair = std::sqrt(sg[i] * sg[i] + sg[i + 1] * sg[i + 1]);
      // floor((q + 256) / 512) + 128, the 128 from the offset (65536 / 512).
      const int u = static_cast<int>((ku * pair * nc[i] + (256.0f + 65536.0f)) * (1.0f / 512.0f));
      const int w =
          static_cast<int>((kv * pair * nc[i + 1] + (256.0f + 65536.0f)) * (1.0f / 512.0f));
      uv[i] = static_cast<std::uint8_t>(std::min(std::max(u, 16), 240));
      uv[i + 1] = static_cast<std::uint8_t>(std::min(std::max(w, 16), 240));
    }
    for (int i = 0; i < tw; ++i) {
      o[2 * i] = yc[i];
      o[2 * i + 1] = uv[i];
    }
  }

  // A tile's linear radiance `lin` (C planes of kT × kT; grey: the first alone) into `out` at
  // (x0, y0); `nz` holds its noise samples (3·kT per row).
  void encode_tile(const float* lin, int x0, int y0, int tw, int th, double gain, bool noisy,
                   const float* nz, bool grey, std::span<std::uint8_t> out,
                   std::uint32_t& clipped) const noexcept {
    if (grey || C == 1) {
      float dn[kT], sg[kT];
      for (int j = 0; j < th; ++j) {
        to_dn(&lin[static_cast<std::size_t>(j) * kT], tw, gain, dn, sg, clipped);
        grey_row(dn, sg, tw, noisy, nz + static_cast<std::size_t>(j) * 3 * kT,
                 out_row(out, x0, y0 + j));
      }
      return;
    }
    encode_colour(lin, x0, y0, tw, th, gain, noisy, nz, out, clipped);
  }

 private:
  // Three channels per pixel with their own noise, then the format (sensor.cpp's encode).
  void encode_colour(const float* lin, int x0, int y0, int tw, int th, double gain, bool noisy,
                     const float* nz, std::span<std::uint8_t> out,
                     std::uint32_t& clipped) const noexcept {
    const float scale = static_cast<float>(gain) * static_cast<float>(SensorChain::kAdcLevels - 1);
    const float* enc = chain.dn_of_level();
    const float* sig = chain.sigma_of_level();
    const std::size_t plane = static_cast<std::size_t>(kT) * kT;
    std::size_t idx = 0;
    std::uint8_t codes[3 * kT];
    for (int j = 0; j < th; ++j) {
      for (int i = 0; i < tw; ++i) {
        for (int c = 0; c < 3; ++c) {
          const float v = lin[static_cast<std::size_t>(c) * plane +
                              static_cast<std::size_t>(j) * kT + static_cast<std::size_t>(i)];
          const int level = SensorChain::adc_level(v, scale, clipped);
          float dn = enc[level];
          if (noisy) {
            dn += sig[level] * nz[idx++];
          }
          codes[i * 3 + c] = code_of_dn(dn);
        }
      }
      std::uint8_t* o = out_row(out, x0, y0 + j);
      if (format == PixelFormat::kRgb24) {
        std::copy(codes, codes + 3 * tw, o);
      } else {
        yuyv_from_rgb(codes, tw, o);
      }
    }
  }

  const SensorChain& chain;
  int W, C;
  PixelFormat format;
  bool linear_curve;      // γ = 1: the sensor's curve is computed, not looked up
  float read2, shot_dn2;  // read noise², shot noise² per unit of full scale [DN²]
};

}  // namespace deckhand::render::loop
