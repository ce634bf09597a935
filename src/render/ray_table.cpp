#include "render/ray_table.h"

#include <limits>
#include <mutex>
#include <utility>

namespace deckhand::render {

std::shared_ptr<const std::vector<Ray>> shared_ray_table(const CameraModel& cam, int S) {
  struct Key {
    Intrinsics k;
    Distortion d;
    int w, h, s;
    bool operator==(const Key& o) const {
      return k.fx == o.k.fx && k.fy == o.k.fy && k.cx == o.k.cx && k.cy == o.k.cy &&
             d.k1 == o.d.k1 && d.k2 == o.d.k2 && d.p1 == o.d.p1 && d.p2 == o.d.p2 &&
             d.k3 == o.d.k3 && w == o.w && h == o.h && s == o.s;
    }
  };
  static std::mutex mutex;
  static std::vector<std::pair<Key, std::weak_ptr<const std::vector<Ray>>>> cache;
  const Key key{cam.intrinsics(), cam.distortion(), cam.width(), cam.height(), S};
  std::lock_guard<std::mutex> lock(mutex);
  for (auto it = cache.begin(); it != cache.end();) {
    if (auto table = it->second.lock()) {
      if (it->first == key) {
        return table;
      }
      ++it;
    } else {
      it = cache.erase(it);
    }
  }
  const int SW = cam.width() * S, SH = cam.height() * S;
  auto table = std::make_shared<std::vector<Ray>>(static_cast<std::size_t>(SW) *
                                                  static_cast<std::size_t>(SH));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int sy = 0; sy < SH; ++sy) {
    const double py = (sy + 0.5) / S - 0.5;
    for (int sx = 0; sx < SW; ++sx) {
      const double px = (sx + 0.5) / S - 0.5;
      const auto xn = cam.undistort_pixel(Vec2(px, py));
      (*table)[static_cast<std::size_t>(sy) * SW + static_cast<std::size_t>(sx)] =
          xn ? Ray{static_cast<float>(xn->x()), static_cast<float>(xn->y())} : Ray{nan, nan};
    }
  }
  cache.emplace_back(key, table);
  return table;
}

}  // namespace deckhand::render
