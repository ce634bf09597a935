// Developer tool (not a test): the detector on photographs, one line per image.
//   hmarker_photo_tool CAMERA TARGET [SETTINGS|-] IMAGE...
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/clock.h"
#include "geometry/camera_file.h"
#include "imageio/image_file.h"
#include "vision/hmarker/hmarker_detector.h"
#include "vision/hmarker/hmarker_settings.h"

using namespace deckhand;
using namespace deckhand::hmarker;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s CAMERA TARGET SETTINGS|- IMAGE...\n", argv[0]);
    return 2;
  }
  const CameraFile cam = load_camera_file(argv[1]);
  const HMarkerTarget target = std::get<HMarkerTarget>(load_target_file(argv[2]).target);
  HMarkerSettings s;
  if (std::string(argv[3]) != "-") {
    TomlDocument doc = TomlDocument::load(argv[3]);
    TableReader root = doc.root();
    TableReader t = root.table("hmarker");
    s = read_hmarker_settings(t);
  }
  HMarkerDetector det(cam.model, HModel::from_target(target), s.detector);
  // TRACK=1 in the environment: each image's prior is the previous detection (a sequence).
  const bool track = std::getenv("TRACK") != nullptr;
  DetectPrior prior;
  for (int i = 4; i < argc; ++i) {
    const imageio::GreyImage g = imageio::read_grey(argv[i]);
    auto cpu_ns = [] {
      timespec ts{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return ts.tv_sec * 1000000000LL + ts.tv_nsec;
    };
    const std::int64_t t0 = cpu_ns();
    const Detection& d = det.detect(g.view(), track ? prior : DetectPrior{});
    prior.valid = d.found;
    prior.pose = d.pose;
    const double ms = (cpu_ns() - t0) * 1e-6;
    std::printf("%s %s path %s reject %s segs %u contour %u/%u ident %u", argv[i],
                d.found ? "FOUND" : "-", to_string(d.path), to_string(d.reject), d.segments,
                d.contour_candidates, det.contour().stats().twelve_gons, d.identified);
    if (d.found) {
      const auto c = cam.model.project(d.pose.t_CT);
      std::printf(
          " centre (%.1f %.1f) z %.3f inl %d/%d ring %d/%d sigma %.2f fit %d drop %d err %.3f %.3f "
          "%.3f %.3f %.3f",
          c ? c->x() : -1, c ? c->y() : -1, d.pose.t_CT.z(), d.refine.inliers_h,
          d.refine.attempted_h, d.refine.inliers_ring, d.refine.attempted_ring, d.refine.sigma_px,
          d.shape_fitted, d.ring_dropped, d.proportion_error[0], d.proportion_error[1],
          d.proportion_error[2], d.proportion_error[3], d.proportion_error[4]);
    } else {
      std::printf(" inl %d/%d ring %d/%d sigma %.2f", d.refine.inliers_h, d.refine.attempted_h,
                  d.refine.inliers_ring, d.refine.attempted_ring, d.refine.sigma_px);
    }
    std::printf(" %.1f ms [", ms);
    for (const auto ns : d.stage_ns) {
      std::printf(" %.1f", ns * 1e-6);
    }
    std::printf(" ]\n");
  }
  return 0;
}
