#include "imageio/overlay.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace deckhand::imageio {

namespace {

void put(RgbImage& img, int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) {
    return;
  }
  std::uint8_t* p = &img.rgb[(static_cast<std::size_t>(y) * img.width + x) * 3];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

void fill_rect(RgbImage& img, double x0, double y0, double x1, double y1, const Rgb& c) {
  const int a = std::max(0, static_cast<int>(std::floor(x0)));
  const int b = std::min(img.width, static_cast<int>(std::ceil(x1)));
  const int d = std::max(0, static_cast<int>(std::floor(y0)));
  const int e = std::min(img.height, static_cast<int>(std::ceil(y1)));
  for (int y = d; y < e; ++y) {
    for (int x = a; x < b; ++x) {
      put(img, x, y, c);
    }
  }
}

}  // namespace

void draw_dot(RgbImage& img, const Vec2& p, double radius, const Rgb& colour) {
  if (!p.allFinite()) {
    return;
  }
  const int r = static_cast<int>(std::ceil(radius));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy <= radius * radius) {
        put(img, static_cast<int>(std::lround(p.x())) + dx,
            static_cast<int>(std::lround(p.y())) + dy, colour);
      }
    }
  }
}

void draw_line(RgbImage& img, const Vec2& a, const Vec2& b, const Rgb& colour, double width) {
  if (!a.allFinite() || !b.allFinite()) {
    return;
  }
  const double len = (b - a).norm();
  const double lim = 4.0 * (img.width + img.height);
  if (len > 10 * lim) {
    return;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(len)));
  for (int i = 0; i <= n; ++i) {
    draw_dot(img, a + (b - a) * (double(i) / n), 0.5 * width, colour);
  }
}

void draw_text(RgbImage& img, double x, double y, const std::string& text, const Rgb& colour,
               int scale) {
  std::vector<char> buf(text.begin(), text.end());
  buf.push_back('\0');
  std::vector<float> quads(static_cast<std::size_t>(text.size() + 1) * 4 * 16 * 4);
  const int n = stb_easy_font_print(0, 0, buf.data(), nullptr, quads.data(),
                                    static_cast<int>(quads.size() * sizeof(float)));
  const double w = stb_easy_font_width(buf.data()) * scale;
  fill_rect(img, x - 3, y - 3, x + w + 3, y + 12.0 * scale + 3, {0, 0, 0});
  // Each quad: 4 vertices of (x, y, z, colour) = 4 floats; axis-aligned rectangles.
  for (int q = 0; q < n; ++q) {
    const float* v = &quads[static_cast<std::size_t>(q) * 16];
    const double qx0 = std::min(v[0], v[8]), qx1 = std::max(v[0], v[8]);
    const double qy0 = std::min(v[1], v[9]), qy1 = std::max(v[1], v[9]);
    fill_rect(img, x + qx0 * scale, y + qy0 * scale, x + qx1 * scale, y + qy1 * scale, colour);
  }
}

}  // namespace deckhand::imageio
