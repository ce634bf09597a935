#pragma once
// Drawing for the overlays of `deckhand detect --overlay`: anti-aliasing-free lines of a given
// width, points and text (stb_easy_font's quads, scaled). Free functions on an RgbImage;
// anything outside the image is clipped. Not for per-frame paths (command-line use).
#include <array>
#include <cstdint>
#include <string>

#include "geometry/pose.h"
#include "imageio/image_file.h"

namespace deckhand::imageio {

using Rgb = std::array<std::uint8_t, 3>;

void draw_line(RgbImage& img, const Vec2& a, const Vec2& b, const Rgb& colour, double width = 2);
void draw_dot(RgbImage& img, const Vec2& p, double radius, const Rgb& colour);
// Text with its top-left corner at (x, y); `scale` × the font's 7-pixel glyphs; a dark box
// behind it keeps it readable on any image.
void draw_text(RgbImage& img, double x, double y, const std::string& text, const Rgb& colour,
               int scale = 2);

}  // namespace deckhand::imageio
