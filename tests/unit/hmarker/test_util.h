#pragma once
// Small helpers shared by the hmarker tests: supersampled polygons, noise, PGM dumps.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/image.h"
#include "geometry/pose.h"

namespace deckhand::hmarker::test {

struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  GreyImage(int w, int h, std::uint8_t fill = 0)
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
  ImageView view() const { return make_view(pixels, PixelFormat::kGrey, width, height); }
  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

inline bool point_in_polygon(const std::vector<Vec2>& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

// Fills a polygon (pixel coordinates, centres at integers) with 8×8 supersampling.
inline void fill_polygon(GreyImage& img, const std::vector<Vec2>& poly, double value_dn) {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const Vec2& p : poly) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  const int ss = 8;
  for (int y = std::max(0, int(y0) - 1); y <= std::min(img.height - 1, int(y1) + 1); ++y) {
    for (int x = std::max(0, int(x0) - 1); x <= std::min(img.width - 1, int(x1) + 1); ++x) {
      int in = 0;
      for (int b = 0; b < ss; ++b) {
        for (int a = 0; a < ss; ++a) {
          in += point_in_polygon(poly, x - 0.5 + (a + 0.5) / ss, y - 0.5 + (b + 0.5) / ss);
        }
      }
      if (in) {
        const double f = double(in) / (ss * ss);
        img.at(x, y) =
            static_cast<std::uint8_t>(std::lround(img.at(x, y) * (1 - f) + value_dn * f));
      }
    }
  }
}

inline void add_noise(GreyImage& img, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (auto& p : img.pixels) {
    p = static_cast<std::uint8_t>(std::clamp<long>(std::lround(p + n(rng)), 0, 255));
  }
}

inline void write_pgm(const std::string& path, const std::uint8_t* data, int w, int h) {
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fprintf(f, "P5\n%d %d\n255\n", w, h);
    std::fwrite(data, 1, static_cast<std::size_t>(w) * h, f);
    std::fclose(f);
  }
}

}  // namespace deckhand::hmarker::test
