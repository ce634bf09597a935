// Developer tool: renders scenario frames, runs the detector, prints what each stage found and
// writes PGM images with the detection drawn in. Not a test; not installed.
//   hmarker_devtool CONDITION FRAME [N] [SEED] [OUT.pgm]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "geometry/camera_file.h"
#include "scenarios.h"
#include "test_util.h"
#include "vision/hmarker/hmarker_detector.h"

using namespace deckhand;
using namespace deckhand::hmarker;

int main(int argc, char** argv) {
  const std::string cond_s = argc > 1 ? argv[1] : "clean";
  const int frame = argc > 2 ? std::atoi(argv[2]) : 0;
  const int n = argc > 3 ? std::atoi(argv[3]) : 100;
  const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  const std::string out = argc > 5 ? argv[5] : "";
  test::Condition c = test::Condition::kClean;
  if (cond_s == "occluded")
    c = test::Condition::kOccluded;
  if (cond_s == "hard")
    c = test::Condition::kHard;
  if (cond_s == "free")
    c = test::Condition::kMarkerFree;
  const CameraFile cam = load_camera_file(DECKHAND_SOURCE_DIR "/config/cameras/cam-pelican.toml");
  const HMarkerTarget target = std::get<HMarkerTarget>(
      load_target_file(DECKHAND_SOURCE_DIR "/config/targets/h1.toml").target);
  const auto seq = test::make_sequence(c, n, seed, target, cam.model);
  test::SynthRenderer renderer(cam.model, target);
  HMarkerDetector det(cam.model, HModel::from_target(target), DetectorParams{});
  int first = frame, last = frame;
  if (frame < 0) {
    first = 0;
    last = n - 1;
  }
  int found = 0;
  for (int i = first; i <= last; ++i) {
    test::SynthStats st;
    auto img = renderer.render(
        test::camera_from_body_pose(seq[static_cast<std::size_t>(i)].target_from_body),
        seq[static_cast<std::size_t>(i)].options, &st);
    const ImageView v = make_view(img, PixelFormat::kGrey, 752, 480);
    const Detection& d = det.detect(v, {});
    const Pose truth_C =
        test::camera_from_body_pose(seq[static_cast<std::size_t>(i)].target_from_body).inverse();
    std::printf(
        "frame %d h=%.2f occ=%.2f: segs %u clusters %u passed %u/%u/%u rois %u ident %u found %d "
        "path %d",
        i, -seq[static_cast<std::size_t>(i)].target_from_body.p.z(), st.h_occluded_fraction,
        d.segments, d.clusters, d.cascade_passed[1], d.cascade_passed[2], d.cascade_passed[3],
        d.roi_candidates, d.identified, d.found, int(d.path));
    if (!d.found) {
      std::printf(" reject=%s inl=%d/%d edges=%d sigma=%.2f contrast=%.0f", to_string(d.reject),
                  d.refine.inliers_h, d.refine.attempted_h, d.refine.edges_supported(),
                  d.refine.sigma_px, d.contrast_dn);
    }
    if (d.found) {
      ++found;
      const Mat3 dR = d.pose.R_CT.transpose() * truth_C.R;
      double ang = rad_to_deg(Eigen::AngleAxisd(dR).angle());
      // Half-turn twin
      const Mat3 Rz = Eigen::AngleAxisd(kPi, Vec3::UnitZ()).toRotationMatrix();
      ang = std::min(
          ang, rad_to_deg(Eigen::AngleAxisd((d.pose.R_CT * Rz).transpose() * truth_C.R).angle()));
      std::printf(" dt=%.2fmm dR=%.3fdeg sigma=%.3f inl=%d/%d ring %d/%d contrast %.0f",
                  (d.pose.t_CT - truth_C.p).norm() * 1000, ang, d.refine.sigma_px,
                  d.refine.inliers_h, d.refine.attempted_h, d.refine.inliers_ring,
                  d.refine.attempted_ring, d.contrast_dn);
    }
    std::printf("  [%.2f %.2f %.2f %.2f %.2f %.2f ms]\n", d.stage_ns[0] / 1e6, d.stage_ns[1] / 1e6,
                d.stage_ns[2] / 1e6, d.stage_ns[3] / 1e6, d.stage_ns[4] / 1e6, d.stage_ns[5] / 1e6);
    if (!out.empty() && first == last) {
      test::write_pgm(out, img.data(), 752, 480);
      FILE* f = std::fopen((out + ".segs.txt").c_str(), "w");
      for (const auto& s : det.ideal_segments()) {
        std::fprintf(f, "%f %f %f %f %f %f\n", s.a.x(), s.a.y(), s.b.x(), s.b.y(), s.normal.x(),
                     s.normal.y());
      }
      std::fclose(f);
    }
  }
  std::printf("found %d / %d\n", found, last - first + 1);
  return 0;
}
