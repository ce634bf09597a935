// The H-1 scene measured on rendered images: corners where the camera model puts them,
// polarity from the target file, occluders seen from their height (parallax).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "physics_support.h"

namespace deckhand::render {
namespace {

using test::Plane;
using test::ViewGeometry;

struct HBench {
  CameraFile cam = test::measuring_camera("cam-pelican", PixelFormat::kGrey);
  TargetFile tgt = test::reference_target("h1");
  const HMarkerTarget& h1() const { return std::get<HMarkerTarget>(tgt.target); }
  Renderer renderer{cam, tgt};
  Plane render(const RenderRequest& req, RenderStats* st = nullptr) {
    return test::plane_of(renderer.render(req, st), cam.model.width(), cam.model.height(),
                          PixelFormat::kGrey, 0);
  }
};

using test::aimed_pose;

// An edge of the H measured on the image: along the edge from a to b (in T), profiles normal
// to it are sampled through the camera model; each profile's 50 % crossing between the paint
// and deck levels is an edge point in T. Returns the least-squares line (point, direction).
struct Line2 {
  Vec2 p, d;
};
std::optional<Line2> measure_edge(const Plane& img, const ViewGeometry& g, const Vec2& a,
                                  const Vec2& b, const Vec2& outward) {
  std::vector<Vec2> pts;
  const double len = (b - a).norm();
  const Vec2 dir = (b - a) / len;
  constexpr double kProfile = 0.015, kStep = 0.0005, kEndMargin = 0.008;
  for (double s = kEndMargin; s <= len - kEndMargin; s += 0.002) {
    const Vec2 base = a + s * dir;
    std::vector<double> off, val;
    for (double o = -kProfile; o <= kProfile + 1e-12; o += kStep) {
      const Vec2 q = base + o * outward;
      const auto px = g.pixel_of(Vec3(q.x(), q.y(), 0));
      if (!px || !g.camera.in_image(*px, 2.0)) {
        off.clear();
        break;
      }
      off.push_back(o);
      val.push_back(img.bilinear(px->x(), px->y()));
    }
    if (off.size() < 10) {
      continue;
    }
    // Paint inside (o < 0), deck outside: levels from the profile's ends.
    const std::size_t k = off.size() / 5;
    double inside = 0, outside = 0;
    for (std::size_t i = 0; i < k; ++i) {
      inside += val[i];
      outside += val[val.size() - 1 - i];
    }
    inside /= k;
    outside /= k;
    const double mid = 0.5 * (inside + outside);
    for (std::size_t i = 0; i + 1 < off.size(); ++i) {
      if ((val[i] - mid) * (val[i + 1] - mid) <= 0 && val[i] != val[i + 1]) {
        const double o = off[i] + (mid - val[i]) * (off[i + 1] - off[i]) / (val[i + 1] - val[i]);
        pts.push_back(base + o * outward);
        break;
      }
    }
  }
  if (pts.size() < 4) {
    return std::nullopt;
  }
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : pts) {
    mean += p;
  }
  mean /= pts.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec2& p : pts) {
    cov += (p - mean) * (p - mean).transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  return Line2{mean, es.eigenvectors().col(1)};
}

Vec2 intersect(const Line2& l1, const Line2& l2) {
  Eigen::Matrix2d A;
  A << l1.d, -l2.d;
  const Eigen::Vector2d t = A.colPivHouseholderQr().solve(l2.p - l1.p);
  return l1.p + t(0) * l1.d;
}

TEST(HPhysics, CornersAreWhereTheCameraModelPutsThem) {
  HBench bench;
  const auto v = bench.h1().vertices();
  struct Case {
    double altitude, roll, pitch, yaw;
  };
  // SPEC §4: 1.0–2.6 m, deck tilt to ±15°, any yaw.
  for (const Case c : {Case{1.0, 0, 0, 0}, Case{1.8, 0, 0, 30}, Case{2.6, 0, 0, 0},
                       Case{1.4, 15, 0, 80}, Case{1.6, -10, 15, 200}, Case{1.2, 8, -15, 300}}) {
    RenderRequest req;
    req.target_from_body = aimed_pose(c.altitude, c.roll, c.pitch, c.yaw);
    req.noise = false;
    RenderStats st;
    const Plane img = bench.render(req, &st);
    ASSERT_EQ(st.h_corners_in_view, 12);
    const ViewGeometry g(bench.cam.model, req.target_from_body);
    // The outline walks clockwise seen from above (x up, y right): outward is the walk
    // direction rotated by -90° in (x, y) — i.e. (d.y, -d.x) points out of the H... checked
    // against the centroid so the test does not hinge on the convention.
    std::array<Line2, 12> edges;
    for (int i = 0; i < 12; ++i) {
      const Vec2 a = v[i], b = v[(i + 1) % 12];
      const Vec2 d = (b - a).normalized();
      Vec2 n(d.y(), -d.x());
      const Vec2 mid = 0.5 * (a + b);
      // Outward: the side whose probe point is outside the H's outline.
      const Vec2 probe = mid + 0.005 * n;
      const bool probe_in_h = std::fabs(probe.x()) <= 0.15 &&
                              ((std::fabs(probe.y()) >= 0.05 && std::fabs(probe.y()) <= 0.09) ||
                               (std::fabs(probe.x()) <= 0.02 && std::fabs(probe.y()) < 0.05));
      if (probe_in_h) {
        n = -n;
      }
      const auto e = measure_edge(img, g, a, b, n);
      ASSERT_TRUE(e) << "edge " << i;
      edges[i] = *e;
    }
    double worst = 0;
    for (int i = 0; i < 12; ++i) {
      // Vertex i joins edge i-1 and edge i.
      const Vec2 corner = intersect(edges[(i + 11) % 12], edges[i]);
      const auto px = g.pixel_of(Vec3(corner.x(), corner.y(), 0));
      ASSERT_TRUE(px);
      worst = std::max(worst, (*px - st.h_corner_px[i]).norm());
    }
    EXPECT_LT(worst, 0.2) << "altitude " << c.altitude << " rpy " << c.roll << " " << c.pitch << " "
                          << c.yaw;
  }
}

TEST(HPhysics, PolarityAndGreyLevelsComeFromTheFileAndRequest) {
  HBench bench;
  RenderRequest req;
  req.target_from_body = test::level_pose(0, 0, 1.5);
  req.noise = false;
  const ViewGeometry g(bench.cam.model, req.target_from_body);
  const auto on_h = *g.pixel_of(Vec3(0.0, 0.07, 0));    // upright
  const auto on_deck = *g.pixel_of(Vec3(0.0, 0.2, 0));  // between the H and the ring
  Plane img = bench.render(req);
  EXPECT_NEAR(img.bilinear(on_h.x(), on_h.y()), 230, 20);
  EXPECT_NEAR(img.bilinear(on_deck.x(), on_deck.y()), 40, 20);
  TargetFile dark = bench.tgt;
  std::get<HMarkerTarget>(dark.target).polarity = MarkerPolarity::kDarkOnLight;
  Renderer r2(bench.cam, dark);
  const Plane inv = test::plane_of(r2.render(req), img.width, img.height, PixelFormat::kGrey, 0);
  EXPECT_NEAR(inv.bilinear(on_h.x(), on_h.y()), 40, 20);
  EXPECT_NEAR(inv.bilinear(on_deck.x(), on_deck.y()), 230, 20);
  // Marker-free deck: the H's place looks like deck.
  req.h.draw_marker = false;
  req.h.draw_ring = false;
  img = bench.render(req);
  EXPECT_NEAR(img.bilinear(on_h.x(), on_h.y()), 40, 20);
}

TEST(HPhysics, OccludersAreSeenFromTheirHeight) {
  // A raised square above the H's centre: its image edge is where the camera model projects the
  // square at its height, not at deck level.
  HBench bench;
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.15, 0.1, -1.5, 0, 0, 0);
  req.noise = false;
  req.h.occluder_dn = 120;
  req.h.occluders = {{Vec2(-0.05, -0.05), Vec2(0.05, -0.05), Vec2(0.05, 0.05), Vec2(-0.05, 0.05)}};
  req.h.occluder_height_m = 0.5;
  RenderStats st;
  const Plane img = bench.render(req, &st);
  EXPECT_GT(st.h_occluded_fraction, 0.1);
  const ViewGeometry g(bench.cam.model, req.target_from_body);
  // Inside the raised square's image: occluder grey (~120 ± texture); the same square's
  // projection at deck level is shifted away from the nadir by the parallax.
  const auto raised_centre = *g.pixel_of(Vec3(0, 0, -0.5));
  const auto deck_centre = *g.pixel_of(Vec3(0, 0, 0));
  EXPECT_GT((raised_centre - deck_centre).norm(), 40.0);
  EXPECT_NEAR(img.bilinear(raised_centre.x(), raised_centre.y()), 120, 25);
  // The raised square's -x edge, seen in the image: the 50 % point between occluder and deck
  // along a line through the square's centre lies at the projection of (-0.05, 0, -0.5).
  const auto edge = *g.pixel_of(Vec3(-0.05, 0, -0.5));
  const auto inside = *g.pixel_of(Vec3(-0.03, 0, -0.5));
  const auto outside = *g.pixel_of(Vec3(-0.07, 0, -0.5));
  const double vin = img.bilinear(inside.x(), inside.y());
  const double vout = img.bilinear(outside.x(), outside.y());
  double best = 1e9, at = 0;
  for (double s = 0; s <= 1.0; s += 0.002) {
    const Vec2 p = inside + s * (outside - inside);
    const double d = std::fabs(img.bilinear(p.x(), p.y()) - 0.5 * (vin + vout));
    if (d < best) {
      best = d;
      at = s;
    }
  }
  const Vec2 found = inside + at * (outside - inside);
  EXPECT_LT((found - edge).norm(), 1.5) << "px (deck texture on one side)";
}

}  // namespace
}  // namespace deckhand::render
