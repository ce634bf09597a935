#include "imageio/image_file.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>

namespace deckhand::imageio {

GreyImage decode_grey(std::string_view bytes, const std::string& name) {
  if (bytes.size() > static_cast<std::size_t>(1) << 30) {
    throw std::runtime_error(name + ": larger than 1 GiB, not read");
  }
  int w = 0, h = 0, channels = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> px(
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                            static_cast<int>(bytes.size()), &w, &h, &channels, 1),
      stbi_image_free);
  if (!px) {
    const char* why = stbi_failure_reason();
    throw std::runtime_error(name + ": not a readable JPEG, PNG or PGM image (" +
                             std::string(why ? why : "unknown format") + ")");
  }
  GreyImage g;
  g.width = w;
  g.height = h;
  g.pixels.assign(px.get(), px.get() + static_cast<std::size_t>(w) * h);
  return g;
}

GreyImage read_grey(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
  }
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) {
    throw std::runtime_error(path + ": read error");
  }
  return decode_grey(bytes, path);
}

RgbImage to_rgb(const GreyImage& g) {
  RgbImage o;
  o.width = g.width;
  o.height = g.height;
  o.rgb.resize(g.pixels.size() * 3);
  for (std::size_t i = 0; i < g.pixels.size(); ++i) {
    o.rgb[3 * i] = o.rgb[3 * i + 1] = o.rgb[3 * i + 2] = g.pixels[i];
  }
  return o;
}

namespace {

void append_bytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                             static_cast<std::size_t>(size));
}

}  // namespace

std::string encode_png(const RgbImage& img) {
  std::string out;
  if (!stbi_write_png_to_func(append_bytes, &out, img.width, img.height, 3, img.rgb.data(),
                              img.width * 3)) {
    throw std::runtime_error("PNG encoding failed");
  }
  return out;
}

}  // namespace deckhand::imageio
