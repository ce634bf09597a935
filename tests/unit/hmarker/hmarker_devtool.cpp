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
#include "vision/hmarker/hmarker_settings.h"

using namespace deckhand;
using namespace deckhand::hmarker;

namespace {

// hmarker_devtool --pgm FILE CAMERA TARGET [SETTINGS|-] [OUT]
int run_pgm(int argc, char** argv) {
  FILE* f = std::fopen(argv[2], "rb");
  if (!f) {
    return 2;
  }
  int w = 0, h = 0, mx = 0;
  if (std::fscanf(f, "P5 %d %d %d", &w, &h, &mx) != 3) {
    return 2;
  }
  std::fgetc(f);
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h);
  if (std::fread(px.data(), 1, px.size(), f) != px.size()) {
    return 2;
  }
  std::fclose(f);
  const CameraFile cam = load_camera_file(argv[3]);
  const HMarkerTarget target = std::get<HMarkerTarget>(load_target_file(argv[4]).target);
  HMarkerSettings s;
  if (argc > 5 && std::string(argv[5]) != "-") {
    TomlDocument doc = TomlDocument::load(argv[5]);
    TableReader root = doc.root();
    TableReader t = root.table("hmarker");
    s = read_hmarker_settings(t);
  }
  HMarkerDetector det(cam.model, HModel::from_target(target), s.detector);
  const Detection& d = det.detect(make_view(px, PixelFormat::kGrey, w, h), {});
  std::printf(
      "%s: segs %u clusters %u passed %u/%u/%u rois %u ident %u found %d path %d reject %s "
      "inl %d/%d ring %d/%d edges %d sigma %.3f contrast %.0f thr %d bimodal %d\n",
      argv[2], d.segments, d.clusters, d.cascade_passed[1], d.cascade_passed[2],
      d.cascade_passed[3], d.roi_candidates, d.identified, d.found, int(d.path),
      to_string(d.reject), d.refine.inliers_h, d.refine.attempted_h, d.refine.inliers_ring,
      d.refine.attempted_ring, d.refine.edges_supported(), d.refine.sigma_px, d.contrast_dn,
      d.threshold.threshold_dn, d.threshold.bimodal());
  if (const SmallMarkerStats* sm = det.small_marker_stats()) {
    std::printf("  small: blobs %u searched %u zoom %.2f\n", sm->blobs, sm->searched, sm->zoom);
  }
  if (d.found) {
    const Vec3 xa = d.pose.R_CT.col(0);
    std::printf("  range %.3f m, x_T in C (%.3f %.3f %.3f)\n", d.pose.t_CT.z(), xa.x(), xa.y(),
                xa.z());
  }
  if (argc > 6) {
    const std::string out = argv[6];
    test::write_pgm(out, px.data(), w, h);
    FILE* g = std::fopen((out + ".segs.txt").c_str(), "w");
    for (const auto& q : det.ideal_segments()) {
      std::fprintf(g, "%f %f %f %f %f %f\n", q.a.x(), q.a.y(), q.b.x(), q.b.y(), q.normal.x(),
                   q.normal.y());
    }
    std::fclose(g);
    g = std::fopen((out + ".cand.txt").c_str(), "w");
    for (const auto& cv : d.candidate.vertices) {
      std::fprintf(g, "c %f %f\n", cv.x(), cv.y());
    }
    const HModel m = HModel::from_target(target);
    for (const auto& pose : {d.vertex_pose, d.found ? d.pose : d.refine.pose}) {
      for (const auto& mv : m.vertex) {
        const auto q = cam.model.project(pose.R_CT * Vec3(mv.x(), mv.y(), 0) + pose.t_CT);
        std::fprintf(g, "p %f %f\n", q ? q->x() : 0, q ? q->y() : 0);
      }
    }
    std::fclose(g);
    if (const SmallMarkerStats* sm = det.small_marker_stats(); sm && sm->searched > 0) {
      // The last small-marker patch and its segments (patch pixels, ideal).
      const ImageView pv = det.small_marker().last_patch();
      std::vector<std::uint8_t> pp(static_cast<std::size_t>(pv.width) * pv.height);
      for (int y = 0; y < pv.height; ++y) {
        std::copy_n(pv.row(y), pv.width, pp.data() + static_cast<std::size_t>(y) * pv.width);
      }
      test::write_pgm(out + ".patch", pp.data(), pv.width, pv.height);
      g = std::fopen((out + ".patch.segs.txt").c_str(), "w");
      for (const auto& q : det.small_marker().patch_detector().ideal_segments()) {
        std::fprintf(g, "%f %f %f %f %f %f\n", q.a.x(), q.a.y(), q.b.x(), q.b.y(), q.normal.x(),
                     q.normal.y());
      }
      std::fclose(g);
      std::fclose(std::fopen((out + ".patch.cand.txt").c_str(), "w"));
    }
  }
  return d.found ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 4 && std::string(argv[1]) == "--pgm") {
    return run_pgm(argc, argv);
  }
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
