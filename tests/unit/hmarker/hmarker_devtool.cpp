// Developer tool: renders scenario frames, runs the detector, prints what each stage found and
// writes PGM images with the detection drawn in. Not a test; not installed.
//   hmarker_devtool CONDITION FRAME [N] [SEED] [OUT.pgm]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/clock.h"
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
  if (!test::parse_condition(cond_s, c)) {
    std::fprintf(stderr, "unknown condition %s\n", cond_s.c_str());
    return 2;
  }
  test::Scenes scenes(DECKHAND_SOURCE_DIR);
  const auto seq = test::make_sequence(c, n, seed, scenes.target, scenes.camera.model);
  HMarkerDetector det(scenes.camera.model, HModel::from_target(scenes.target), DetectorParams{});
  int first = frame, last = frame;
  if (frame < 0) {
    first = 0;
    last = n - 1;
  }
  int found = 0;
  std::int64_t render_ns = 0;
  for (int i = first; i <= last; ++i) {
    const auto& fr = seq[static_cast<std::size_t>(i)];
    render::RenderStats st;
    const std::int64_t t0 = monotonic_ns();
    auto img = scenes.render(fr, &st);
    render_ns += monotonic_ns() - t0;
    const ImageView v = make_view(img, PixelFormat::kGrey, 752, 480);
    const Detection& d = det.detect(v, {});
    const Pose truth_C =
        camera_pose_in_target(fr.request.target_from_body, CameraMount::spec_default()).inverse();
    std::printf(
        "frame %d h=%.2f occ=%.2f: segs %u clusters %u passed %u/%u/%u rois %u ident %u found %d "
        "path %d",
        i, -fr.request.target_from_body.p.z(), st.h_occluded_fraction, d.segments, d.clusters,
        d.cascade_passed[1], d.cascade_passed[2], d.cascade_passed[3], d.roi_candidates,
        d.identified, d.found, int(d.path));
    if (!d.found) {
      std::printf(" reject=%s inl=%d/%d edges=%d sigma=%.2f contrast=%.0f", to_string(d.reject),
                  d.refine.inliers_h, d.refine.attempted_h, d.refine.edges_supported(),
                  d.refine.sigma_px, d.contrast_dn);
    } else {
      ++found;
      const Mat3 Rz = Eigen::AngleAxisd(kPi, Vec3::UnitZ()).toRotationMatrix();
      double ang = rad_to_deg(Eigen::AngleAxisd(d.pose.R_CT.transpose() * truth_C.R).angle());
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
      f = std::fopen((out + ".cand.txt").c_str(), "w");
      for (const auto& cv : d.candidate.vertices) {
        std::fprintf(f, "c %f %f\n", cv.x(), cv.y());
      }
      const HModel m = HModel::from_target(scenes.target);
      for (const auto& pose : {d.vertex_pose, d.refine.pose}) {
        for (const auto& mv : m.vertex) {
          const auto px =
              scenes.camera.model.project(pose.R_CT * Vec3(mv.x(), mv.y(), 0) + pose.t_CT);
          std::fprintf(f, "p %f %f\n", px ? px->x() : 0, px ? px->y() : 0);
        }
      }
      std::fclose(f);
    }
  }
  std::printf("found %d / %d   (render %.1f ms/frame)\n", found, last - first + 1,
              render_ns / 1e6 / (last - first + 1));
  return 0;
}
