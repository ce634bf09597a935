#include "render/sensor.h"

#include <algorithm>
#include <cmath>

#include "render/det_math.h"

namespace deckhand::render {

SensorChain::SensorChain(const SensorModel& sensor, int width, int height)
    : sensor_(sensor),
      width_(width),
      height_(height),
      scratch_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
      enc_(kAdcLevels),
      sigma_(kAdcLevels),
      noise_(static_cast<std::size_t>(width) * 3),
      codes_(static_cast<std::size_t>(width) * 3) {
  if (sensor_.psf_sigma_px > 0.05) {
    const double s = sensor_.psf_sigma_px;
    radius_ = static_cast<int>(std::ceil(3.0 * s));
    kernel_.resize(static_cast<std::size_t>(2 * radius_ + 1));
    double sum = 0.0;
    std::vector<double> k(kernel_.size());
    for (int i = -radius_; i <= radius_; ++i) {
      k[static_cast<std::size_t>(i + radius_)] = det::exp(-0.5 * i * i / (s * s));
      sum += k[static_cast<std::size_t>(i + radius_)];
    }
    for (std::size_t i = 0; i < k.size(); ++i) {
      kernel_[i] = static_cast<float>(k[i] / sum);
    }
  }
  const double inv_gamma = 1.0 / sensor_.gamma;
  const double read = sensor_.read_noise_dn;
  for (int level = 0; level < kAdcLevels; ++level) {
    const double x = static_cast<double>(level) / (kAdcLevels - 1);
    enc_[static_cast<std::size_t>(level)] = static_cast<float>(encode_value(x));
    // Shot noise σ (linear, full-scale units) carried through the curve's slope at x.
    const double xs = std::max(x, 0.5 / (kAdcLevels - 1));
    const double slope = 255.0 * inv_gamma * det::pow(xs, inv_gamma - 1.0);
    const double shot = slope * std::sqrt(xs / sensor_.full_well_e);
    sigma_[static_cast<std::size_t>(level)] =
        static_cast<float>(std::sqrt(read * read + shot * shot));
  }
}

double SensorChain::encode_value(double linear) const noexcept {
  if (linear <= 0.0) {
    return 0.0;
  }
  if (linear >= 1.0) {
    return 255.0;
  }
  return sensor_.gamma == 1.0 ? 255.0 * linear : 255.0 * det::pow(linear, 1.0 / sensor_.gamma);
}

double SensorChain::linear_from_dn(double dn) const noexcept {
  const double e = std::clamp(dn / 255.0, 0.0, 1.0);
  return sensor_.gamma == 1.0 ? e : det::pow(e, sensor_.gamma);
}

void SensorChain::blur(std::span<float> plane_span) noexcept {
  float* __restrict plane = plane_span.data();
  float* __restrict scratch = scratch_.data();
  if (radius_ == 0) {
    return;
  }
  const int r = radius_;
  const int W = width_, H = height_;
  const float* k = kernel_.data();
  const int taps = 2 * r + 1;
  // Horizontal: plane → scratch. Every output sums its taps in the same order (t ascending),
  // interior and border alike, and the loop over x vectorises without reassociation.
  for (int y = 0; y < H; ++y) {
    const float* __restrict in = plane + static_cast<std::size_t>(y) * W;
    float* __restrict out = scratch + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      out[x] = 0.0f;
    }
    for (int t = 0; t < taps; ++t) {
      const float kt = k[t];
      for (int x = 0; x < std::min(r, W); ++x) {
        out[x] += kt * in[std::clamp(x + t - r, 0, W - 1)];
      }
      for (int x = r; x < W - r; ++x) {
        out[x] += kt * in[x + t - r];
      }
      for (int x = std::max(W - r, r); x < W; ++x) {
        out[x] += kt * in[std::clamp(x + t - r, 0, W - 1)];
      }
    }
  }
  // Vertical: scratch → plane, row at a time (contiguous inner loop).
  for (int y = 0; y < H; ++y) {
    float* __restrict out = plane + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      out[x] = 0.0f;
    }
    for (int t = 0; t < taps; ++t) {
      const int yy = std::clamp(y + t - r, 0, H - 1);
      const float* __restrict in = scratch + static_cast<std::size_t>(yy) * W;
      const float kt = k[t];
      for (int x = 0; x < W; ++x) {
        out[x] += kt * in[x];
      }
    }
  }
}

std::uint32_t SensorChain::encode(std::span<const float> planes, int channels, double gain,
                                  PixelFormat format, bool noise, GaussianSampler& gauss,
                                  std::span<std::uint8_t> out) noexcept {
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  const float scale = static_cast<float>(gain) * static_cast<float>(kAdcLevels - 1);
  const float* enc = enc_.data();
  const float* sigma = sigma_.data();
  std::uint32_t clipped = 0;
  // One row at a time: the row's noise first (a tight loop over the sampler), then a
  // branch-free ADC → curve → noise → 8-bit pass. Samples are drawn in pixel order, channel
  // order R, G, B, so the stream (and the output) is fixed by the seed.
  const std::size_t row_values =
      static_cast<std::size_t>(width_) * static_cast<std::size_t>(channels);
  float* nz = noise_.data();
  std::uint8_t* codes = codes_.data();
  for (int y = 0; y < height_; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
    if (noise) {
      gauss.fill(nz, row_values);
    }
    for (int x = 0; x < width_; ++x) {
      for (int c = 0; c < channels; ++c) {
        const float v = planes[static_cast<std::size_t>(c) * n + row + static_cast<std::size_t>(x)];
        const int level = adc_level(v, scale, clipped);
        const std::size_t k = static_cast<std::size_t>(x) * static_cast<std::size_t>(channels) +
                              static_cast<std::size_t>(c);
        float dn = enc[level];
        if (noise) {
          dn += sigma[level] * nz[k];
        }
        codes[k] = code_of_dn(dn);
      }
    }
    if (channels == 1) {
      std::copy(codes, codes + width_, out.begin() + static_cast<std::ptrdiff_t>(row));
    } else if (format == PixelFormat::kRgb24) {
      std::copy(codes, codes + row_values, out.begin() + static_cast<std::ptrdiff_t>(row * 3));
    } else if (format == PixelFormat::kYuyv) {
      yuyv_from_rgb(codes, width_, out.data() + row * 2);
    }
  }
  return clipped;
}

}  // namespace deckhand::render
