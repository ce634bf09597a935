// The H detector on real photographs (../shared/realdata/helipad, read in place, never copied
// into the project; SOURCES.md there has the licences and per-image notes): a white H in a dark
// octagon seen by a calibrated Raspberry Pi camera (640×480) and by an uncalibrated video camera
// (640×360), and a thin dark H in a circle on white paper (600×400, anisotropically resized).
//
// Checked against what the data set itself gives, none of it from this detector:
//   - every image whose H is fully in view and at least ~15 px long is detected; the negatives
//     (no H in view) give nothing;
//   - where a YOLO box is labelled, the H's centre lies inside it;
//   - on the four Pi-camera frames where the ArUco tag printed beside the H is found (the
//     DERIVED file: tag corners and pose by OpenCV), the H's axis keeps one angle to the tag's
//     x axis (yaw consistent across the sequence, modulo the H's half turn), its centre sits at
//     one place in the tag's frame in the three frames of the 2020-09-25 recording (the paper did
//     not move), and its range follows the tag's distance.
// The rest (H too small, blurred, or only partly in view) are counted and printed, not asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/camera_file.h"
#include "imageio/image_file.h"
#include "targets/target_file.h"
#include "vision/hmarker/hmarker_detector.h"

namespace deckhand::hmarker {
namespace {

namespace fs = std::filesystem;

const fs::path kData = DECKHAND_REALDATA_DIR;

enum class Expect { kDetect, kNone, kReport };

struct Photo {
  const char* file;
  const char* camera;  // config/cameras/<camera>.toml
  const char* target;  // config/targets/<target>.toml
  Expect expect;
  const char* why;
};

constexpr const char* kPi = "helipad-yolo-picam";
constexpr const char* kVid = "uncalibrated-640x360";
constexpr const char* kPhone = "uncalibrated-600x400";
constexpr const char* kOct = "helipad-yolo-octagon";
constexpr const char* kThin = "yolo-mark-thin-h";

// The per-image notes of SOURCES.md decide the expectation; the H's size was measured by eye.
const std::vector<Photo>& photos() {
  static const std::vector<Photo> p = {
      {"thinhhoang95_helipad-yolo_image0000_1601026556.672205.jpg", kPi, kOct, Expect::kDetect,
       "near nadir, H 20 px"},
      {"thinhhoang95_helipad-yolo_image0001_1595396175.393161.jpg", kPi, kOct, Expect::kDetect,
       "tilted pad, H 22 px"},
      {"thinhhoang95_helipad-yolo_image0040_1601026561.787125.jpg", kPi, kOct, Expect::kDetect,
       "near nadir, H 24 px"},
      {"thinhhoang95_helipad-yolo_image0064_1601026564.900704.jpg", kPi, kOct, Expect::kReport,
       "motion blur, H 22 px: legs smeared 6 px sideways"},
      {"thinhhoang95_helipad-yolo_image0104_1601026569.898683.jpg", kPi, kOct, Expect::kReport,
       "strong blur: strokes smeared into the octagon"},
      {"thinhhoang95_helipad-yolo_image0136_1601026573.896996.jpg", kPi, kOct, Expect::kReport,
       "blur, H 20 px at the frame's vignetted bottom"},
      {"thinhhoang95_helipad-yolo_image0152_1601026575.895871.jpg", kPi, kOct, Expect::kDetect,
       "octagon cut by the top edge, H in view"},
      {"thinhhoang95_helipad-yolo_image0160_1601026576.898911.jpg", kPi, kOct, Expect::kNone,
       "no marker in view"},
      {"thinhhoang95_helipad-yolo_image0176_1601026578.894884.jpg", kPi, kOct, Expect::kDetect,
       "small, H 16 px"},
      {"thinhhoang95_helipad-yolo_img_001.jpg", kVid, kOct, Expect::kDetect, "oblique, H 22 px"},
      {"thinhhoang95_helipad-yolo_img_031.jpg", kVid, kOct, Expect::kDetect, "close, H 45 px"},
      {"thinhhoang95_helipad-yolo_img_061.jpg", kVid, kOct, Expect::kReport,
       "far and strongly oblique, H 8 px"},
      {"thinhhoang95_helipad-yolo_img_101.jpg", kVid, kOct, Expect::kDetect,
       "close, strong perspective"},
      {"thinhhoang95_helipad-yolo_img_131.jpg", kVid, kOct, Expect::kDetect, "rotated, oblique"},
      {"thinhhoang95_helipad-yolo_img_191.jpg", kVid, kOct, Expect::kNone,
       "H out of frame (octagon top only)"},
      {"thinhhoang95_helipad-yolo_img_211.jpg", kVid, kOct, Expect::kReport,
       "far and oblique, H 9 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_125848_00000000.jpg", kPhone, kThin,
       Expect::kDetect, "30° oblique, H 25 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_125848_00000020.jpg", kPhone, kThin,
       Expect::kDetect, "near nadir, H 41 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_125848_00000070.jpg", kPhone, kThin,
       Expect::kReport, "tiny marker at the back of the bench, H 5 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_125935_00000040.jpg", kPhone, kThin,
       Expect::kDetect, "oblique and rotated, H 30 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_125935_00000060.jpg", kPhone, kThin,
       Expect::kDetect, "very close, circle cut by the frame, H 80 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_130046_00000040.jpg", kPhone, kThin,
       Expect::kDetect, "floor, rotated 45°, H 20 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_130240_00000040.jpg", kPhone, kThin,
       Expect::kDetect, "about 3 m, H 15 px"},
      {"thinhhoang95_yolo-mark-helipad_20190926_130336_00000040.jpg", kPhone, kThin,
       Expect::kReport, "about 4 m among clutter, H 8 px"},
  };
  return p;
}

struct Box {
  double cx, cy, w, h;  // pixels
  bool contains(const Vec2& p) const {
    return std::abs(p.x() - cx) <= w / 2 && std::abs(p.y() - cy) <= h / 2;
  }
};

std::optional<Box> yolo_box(const std::string& jpg, int width, int height) {
  const fs::path label = kData / "meta" / (fs::path(jpg).stem().string() + ".txt");
  std::ifstream f(label);
  int cls = 0;
  Box b{};
  if (!(f >> cls >> b.cx >> b.cy >> b.w >> b.h)) {
    return std::nullopt;
  }
  return Box{b.cx * width, b.cy * height, b.w * width, b.h * height};
}

struct Tag {
  std::array<Vec2, 4> corners;
  cv::Vec3d rvec, tvec;
};

// The DERIVED ArUco file: "<file>\tid=0 corners=[...] rvec=[...] tvec_m=[...] ...".
std::map<std::string, Tag> aruco_tags() {
  std::map<std::string, Tag> tags;
  std::ifstream f(kData / "meta" / "thinhhoang95_helipad-yolo_aruco_pose_DERIVED.txt");
  std::string line;
  auto numbers = [](const std::string& s, const std::string& key, int n) {
    std::vector<double> v;
    const auto at = s.find(key + "=[");
    if (at == std::string::npos) {
      return v;
    }
    std::stringstream in(s.substr(at + key.size() + 2));
    for (int i = 0; i < n; ++i) {
      double x = 0;
      char sep = 0;
      in >> x >> sep;
      v.push_back(x);
    }
    return v;
  };
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    const auto tab = line.find('\t');
    const auto c = numbers(line, "corners", 8), r = numbers(line, "rvec", 3),
               t = numbers(line, "tvec_m", 3);
    if (tab == std::string::npos || c.size() != 8 || r.size() != 3 || t.size() != 3) {
      continue;
    }
    Tag tag;
    for (int i = 0; i < 4; ++i) {
      tag.corners[static_cast<std::size_t>(i)] = {c[static_cast<std::size_t>(2 * i)],
                                                  c[static_cast<std::size_t>(2 * i + 1)]};
    }
    tag.rvec = {r[0], r[1], r[2]};
    tag.tvec = {t[0], t[1], t[2]};
    tags[line.substr(0, tab)] = tag;
  }
  return tags;
}

double wrap_half_turn_deg(double a) {
  while (a > 90)
    a -= 180;
  while (a <= -90)
    a += 180;
  return a;
}

struct Outcome {
  bool found = false;
  Vec2 centre_px = Vec2::Zero();
  Vec3 t_CT = Vec3::Zero();
  double axis_deg = 0;  // image angle of the H's x_T axis
  double range_m = 0;
  DetectPath path = DetectPath::kNone;
};

Outcome detect_photo(const Photo& p) {
  const std::string path = (kData / p.file).string();
  // Decoded as `deckhand detect` decodes it (src/imageio: stb), not by OpenCV.
  const imageio::GreyImage img = imageio::read_grey(path);
  const std::string src = DECKHAND_SOURCE_DIR;
  CameraFile cam = load_camera_file(src + "/config/cameras/" + p.camera + ".toml");
  EXPECT_EQ(cam.model.width(), img.width) << p.file;
  EXPECT_EQ(cam.model.height(), img.height) << p.file;
  const auto target = std::get<HMarkerTarget>(
      load_target_file(src + "/config/targets/" + p.target + ".toml").target);
  HMarkerDetector det(cam.model, HModel::from_target(target), DetectorParams{});
  const ImageView v = img.view();
  const Detection& d = det.detect(v, {});
  Outcome o;
  o.found = d.found;
  o.path = d.path;
  if (!d.found) {
    return o;
  }
  const auto c = cam.model.project(d.pose.t_CT);
  const auto a = cam.model.project(d.pose.t_CT + d.pose.R_CT.col(0) * target.length_m / 2);
  o.centre_px = c.value_or(Vec2::Zero());
  const Vec2 ax = a.value_or(Vec2::Zero()) - o.centre_px;
  o.axis_deg = rad_to_deg(std::atan2(ax.y(), ax.x()));
  o.range_m = d.pose.t_CT.norm();
  o.t_CT = d.pose.t_CT;
  return o;
}

TEST(RealPhotographs, EveryHInViewIsFoundWhereTheLabelsPutIt) {
  if (!fs::is_directory(kData)) {
    GTEST_SKIP() << "real photographs not found at " << kData
                 << " (configure with -DDECKHAND_REALDATA_DIR=.../shared/realdata/helipad)";
  }
  const auto tags = aruco_tags();
  ASSERT_EQ(tags.size(), 4u) << "the DERIVED ArUco file lists the tag in four frames";
  int must = 0, found_must = 0, report = 0, found_report = 0;
  std::vector<double> tag_angle;
  std::vector<Vec3> in_tag_frame;
  std::printf("%-62s %-7s %s\n", "image", "result", "centre px / axis / range");
  for (const Photo& p : photos()) {
    SCOPED_TRACE(p.file);
    const Outcome o = detect_photo(p);
    std::printf("%-62s %-7s", p.file,
                o.found ? (o.path == DetectPath::kSmall ? "small" : "frame") : "-");
    if (o.found) {
      std::printf(" (%.1f, %.1f) %.1f° %.2f m", o.centre_px.x(), o.centre_px.y(), o.axis_deg,
                  o.range_m);
    }
    std::printf("  [%s]\n", p.why);
    switch (p.expect) {
      case Expect::kDetect:
        ++must;
        found_must += o.found;
        EXPECT_TRUE(o.found) << "H fully in view: " << p.why;
        break;
      case Expect::kNone:
        EXPECT_FALSE(o.found) << "no H in view, yet one was found at " << o.centre_px.transpose();
        break;
      case Expect::kReport:
        ++report;
        found_report += o.found;
        break;
    }
    if (!o.found) {
      continue;
    }
    const std::string camera = p.camera;
    const int w = camera == kPhone ? 600 : 640,
              h = camera == kVid ? 360 : (camera == kPi ? 480 : 400);
    if (const auto box = yolo_box(p.file, w, h)) {
      EXPECT_TRUE(box->contains(o.centre_px))
          << "centre " << o.centre_px.transpose() << " outside the labelled box (" << box->cx
          << ", " << box->cy << ") ± (" << box->w / 2 << ", " << box->h / 2 << ")";
    }
    if (const auto t = tags.find(p.file); t != tags.end()) {
      const Tag& tag = t->second;
      const Vec2 tx = (tag.corners[1] - tag.corners[0]) + (tag.corners[2] - tag.corners[3]);
      tag_angle.push_back(wrap_half_turn_deg(o.axis_deg - rad_to_deg(std::atan2(tx.y(), tx.x()))));
      // The H's centre in the tag's frame (OpenCV marker axes: x right, y up, z out).
      cv::Mat R;
      cv::Rodrigues(tag.rvec, R);
      Mat3 Rt;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          Rt(r, c) = R.at<double>(r, c);
        }
      }
      const Vec3 tv(tag.tvec[0], tag.tvec[1], tag.tvec[2]);
      const Vec3 in_tag = Rt.transpose() * (o.t_CT - tv);
      if (std::string(p.file).find("_1601") != std::string::npos) {
        in_tag_frame.push_back(in_tag);
      }
      // Same print, same distance: the H's range follows the tag's (its size was set from the
      // tag in one frame, so this checks the other frames, not the scale).
      EXPECT_NEAR(o.range_m / tv.norm(), 1.0, 0.15)
          << "range " << o.range_m << " m, tag at " << tv.norm() << " m";
      std::printf(
          "    tag at %.2f m; H centre in the tag frame (%.3f, %.3f, %.3f) m; H axis − tag x "
          "%.1f°\n",
          tv.norm(), in_tag.x(), in_tag.y(), in_tag.z(), tag_angle.back());
    }
  }
  // Yaw consistent across the sequence: one H-to-tag angle (modulo the half turn) in all frames.
  ASSERT_EQ(tag_angle.size(), 4u) << "the H must be found in all four frames with the tag";
  double sx = 0, sy = 0;  // circular mean of the doubled angles (period 180°)
  for (double a : tag_angle) {
    sx += std::cos(deg_to_rad(2 * a));
    sy += std::sin(deg_to_rad(2 * a));
  }
  const double mean = rad_to_deg(std::atan2(sy, sx)) / 2;
  for (double a : tag_angle) {
    EXPECT_LT(std::abs(wrap_half_turn_deg(a - mean)), 5.0)
        << "H-to-tag angle " << a << "° vs the mean " << mean << "°";
  }
  ASSERT_EQ(in_tag_frame.size(), 3u);
  Vec3 centre = Vec3::Zero();
  for (const Vec3& q : in_tag_frame) {
    centre += q / 3.0;
  }
  for (const Vec3& q : in_tag_frame) {
    EXPECT_LT((q - centre).head<2>().norm(), 0.03)
        << "H at " << q.transpose() << " in the tag frame, mean " << centre.transpose();
  }
  std::printf(
      "H-to-tag angle %.1f° (mean, modulo 180°); H centre %.3f m from the tag's (the repo "
      "says 0.245 m)\n",
      mean, centre.head<2>().norm());
  std::printf("fully in view: %d/%d found; small, blurred or cut: %d/%d found\n", found_must, must,
              found_report, report);
  RecordProperty("found_in_view", found_must);
  RecordProperty("found_rest", found_report);
}

}  // namespace
}  // namespace deckhand::hmarker
