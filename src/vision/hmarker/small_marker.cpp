#include "vision/hmarker/small_marker.h"

#include <algorithm>
#include <cmath>

#include "vision/hmarker/hmarker_detector.h"

namespace deckhand::hmarker {

namespace {

// The patch detector: no tracking (one patch per candidate), no small-marker search of its own,
// every segment of the patch examined (the cascade's curves are in frame pixels per metre).
DetectorParams patch_params(const DetectorParams& frame) {
  DetectorParams p = frame;
  p.small.enabled = false;
  p.tracking = false;
  p.max_candidates = 0;
  p.full_frame_fallback = true;
  // 20 px of H: ~150 edge samples, whose count differs between the branches by noise alone.
  p.branch_tie_share = 0.10;
  return p;
}

HModel mask_model(HModel m) {
  m.polarity = MarkerPolarity::kLightOnDark;
  return m;
}

CameraModel patch_camera(const CameraModel& frame, int side) {
  CameraModel c("patch", side, side, PixelFormat::kGrey, frame.intrinsics(), frame.distortion());
  return c;
}

}  // namespace

SmallMarkerSearch::SmallMarkerSearch(const CameraModel& camera, const HModel& model,
                                     const DetectorParams& params)
    : camera_(camera),
      model_(model),
      params_(params.small),
      base_gradient_(params.edlines.gradient_threshold),
      base_anchor_(params.edlines.anchor_threshold),
      base_sigma_px_(params.verify.max_sigma_px),
      contour_in_patch_(params.contour.enabled),
      polarity_(model.polarity),
      integral_(camera.width() + 1, camera.height() + 1),
      mask_(camera.width(), camera.height()),
      components_(camera, mask_model(model), ContourParams{}),
      blobs_(512),
      patch_(params.small.patch_px, params.small.patch_px),
      detector_(std::make_unique<HMarkerDetector>(patch_camera(camera, params.small.patch_px),
                                                  model, patch_params(params))) {
  const double lx = model.x_lines[3] - model.x_lines[0], wy = model.y_lines[3] - model.y_lines[0];
  fill_min_ = 1;
  fill_max_ = 0;
  for (int deg = 0; deg <= 90; deg += 5) {
    const double c = std::abs(std::cos(deg_to_rad(deg))), s = std::abs(std::sin(deg_to_rad(deg)));
    const double fill = model.paint_area_m2 / ((lx * c + wy * s) * (lx * s + wy * c));
    fill_min_ = std::min(fill_min_, fill);
    fill_max_ = std::max(fill_max_, fill);
  }
  // The H's bounding box at the ends of the altitude envelope: seen edge-on to 45° of tilt at
  // the highest, diagonal at the lowest. Blobs outside cannot be it.
  const double f = std::max(camera.intrinsics().fx, camera.intrinsics().fy);
  side_min_px_ =
      std::max<double>(params_.min_box_px, 0.7 * std::min(lx, wy) * f / params.max_altitude_m);
  side_max_px_ =
      std::min<double>(params_.max_box_px, std::hypot(lx, wy) * f / params.min_altitude_m);
}

SmallMarkerSearch::~SmallMarkerSearch() = default;

ImageView SmallMarkerSearch::last_patch() const noexcept {
  ImageView v;
  v.data = patch_.data();
  v.width = patch_w_;
  v.height = patch_h_;
  v.stride_bytes = static_cast<std::size_t>(params_.patch_px);
  v.format = PixelFormat::kGrey;
  return v;
}

bool SmallMarkerSearch::plausible(const Blob& b) const noexcept {
  const int side = std::max(b.box.width(), b.box.height());
  if (side < side_min_px_ || side > side_max_px_) {
    return false;
  }
  // The whole H must be in view: a blob touching the border is cut.
  if (b.box.x0 <= 0 || b.box.y0 <= 0 || b.box.x1 >= camera_.width() ||
      b.box.y1 >= camera_.height()) {
    return false;
  }
  const double fill = double(b.area) / (double(b.box.width()) * b.box.height());
  return fill >= params_.fill_low * fill_min_ && fill <= params_.fill_high * fill_max_;
}

void SmallMarkerSearch::adaptive_mask(const ImageView& grey) {
  const int W = std::min(grey.width, camera_.width()), H = std::min(grey.height, camera_.height());
  std::fill_n(integral_.row(0), W + 1, 0u);
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* src = grey.row(y);
    const std::uint32_t* above = integral_.row(y);
    std::uint32_t* cur = integral_.row(y + 1);
    std::uint32_t run = 0;
    cur[0] = 0;
    for (int x = 0; x < W; ++x) {
      run += src[x];
      cur[x + 1] = above[x + 1] + run;
    }
  }
  const int r = params_.adaptive_radius_px;
  const int off = params_.adaptive_offset_dn;
  const bool light = polarity_ == MarkerPolarity::kLightOnDark;
  for (int y = 0; y < H; ++y) {
    const int ya = std::max(0, y - r), yb = std::min(H, y + r + 1);
    const std::uint32_t* ta = integral_.row(ya);
    const std::uint32_t* tb = integral_.row(yb);
    const std::uint8_t* src = grey.row(y);
    std::uint8_t* m = mask_.row(y);
    auto one = [&](int x) {
      const int xa = std::max(0, x - r), xb = std::min(W, x + r + 1);
      const std::uint32_t sum = tb[xb] - tb[xa] - ta[xb] + ta[xa];
      const int n = (yb - ya) * (xb - xa);
      const int v = src[x] * n;
      const bool paint =
          light ? v > static_cast<int>(sum) + off * n : v < static_cast<int>(sum) - off * n;
      m[x] = paint ? 255 : 0;
    };
    // Interior columns: the window never clips, so the loop is branch-free (and vectorises).
    const int lo = std::min(W, r), hi = std::max(lo, W - r - 1);
    for (int x = 0; x < lo; ++x) {
      one(x);
    }
    {
      const int n = (yb - ya) * (2 * r + 1);
      const int bias = light ? off * n : -off * n;
      for (int x = lo; x < hi; ++x) {
        const int sum = static_cast<int>(tb[x + r + 1] - tb[x - r] - ta[x + r + 1] + ta[x - r]);
        const int v = src[x] * n - sum - bias;
        m[x] = static_cast<std::uint8_t>(light ? (v > 0 ? 255 : 0) : (v < 0 ? 255 : 0));
      }
    }
    for (int x = hi; x < W; ++x) {
      one(x);
    }
  }
}

bool SmallMarkerSearch::search(const ImageView& grey, const DetectPrior& prior, Detection& out) {
  stats_ = {};
  adaptive_mask(grey);
  ImageView mv;
  mv.data = mask_.data();
  mv.width = std::min(grey.width, camera_.width());
  mv.height = std::min(grey.height, camera_.height());
  mv.stride_bytes = static_cast<std::size_t>(mask_.width());
  ThresholdResult half;
  half.threshold_dn = 127;
  stats_.blobs = static_cast<std::uint32_t>(components_.blobs(mv, half, blobs_));
  int tried = 0;
  for (const Blob& b : blobs_) {
    if (tried >= params_.max_candidates) {
      break;
    }
    if (!plausible(b)) {
      continue;
    }
    ++tried;
    if (search_region(grey, b.box, prior, out, params_.min_box_iou)) {
      return true;
    }
  }
  return false;
}

bool SmallMarkerSearch::search_region(const ImageView& grey, const PixelRect& box,
                                      const DetectPrior& prior, Detection& out, double min_iou) {
  const int W = std::min(grey.width, camera_.width()), H = std::min(grey.height, camera_.height());
  const double side = std::max(box.width(), box.height());
  if (!(side > 0)) {
    return false;
  }
  ++stats_.searched;
  const double m = params_.margin_share * side + 4;
  const double x0 = std::max(0.0, box.x0 - m), y0 = std::max(0.0, box.y0 - m);
  const double x1 = std::min(double(W), box.x1 + m), y1 = std::min(double(H), box.y1 + m);
  const double P = params_.patch_px;
  // H's under 12 px get more zoom (their strokes are 1–2 px): up to 1.5× max_zoom.
  double k = std::clamp(params_.target_px / side, 1.0,
                        side < 12 ? 1.5 * params_.max_zoom : params_.max_zoom);
  k = std::min({k, P / (x1 - x0), P / (y1 - y0)});
  const int pw = std::min(params_.patch_px, static_cast<int>((x1 - x0) * k));
  const int ph = std::min(params_.patch_px, static_cast<int>((y1 - y0) * k));
  if (pw < 16 || ph < 16) {
    return false;
  }
  // Bilinear resampling: patch pixel u sees frame x = x0 + (u + 0.5)/k − 0.5.
  for (int v = 0; v < ph; ++v) {
    const double fy = std::clamp(y0 + (v + 0.5) / k - 0.5, 0.0, H - 1.0);
    const int iy = std::min(static_cast<int>(fy), H - 2 < 0 ? 0 : H - 2);
    const double wy = fy - iy;
    const std::uint8_t* r0 = grey.row(iy);
    const std::uint8_t* r1 = grey.row(std::min(iy + 1, H - 1));
    std::uint8_t* dst = patch_.row(v);
    for (int u = 0; u < pw; ++u) {
      const double fx = std::clamp(x0 + (u + 0.5) / k - 0.5, 0.0, W - 1.0);
      const int ix = std::min(static_cast<int>(fx), W - 2 < 0 ? 0 : W - 2);
      const double wx = fx - ix;
      const int ix1 = std::min(ix + 1, W - 1);
      const double top = r0[ix] + wx * (r0[ix1] - r0[ix]);
      const double bot = r1[ix] + wx * (r1[ix1] - r1[ix]);
      dst[u] = static_cast<std::uint8_t>(top + wy * (bot - top) + 0.5);
    }
  }
  const Intrinsics& f = camera_.intrinsics();
  const Intrinsics kp{k * f.fx, k * f.fy, (f.cx - x0 + 0.5) * k - 0.5, (f.cy - y0 + 0.5) * k - 0.5};
  detector_->set_pixel_grid(
      kp, pw, ph, std::max(6, static_cast<int>(std::lround(base_gradient_ / k))),
      std::max(2, static_cast<int>(std::lround(base_anchor_ / k))), base_sigma_px_ * k);
  patch_w_ = pw;
  patch_h_ = ph;
  const ImageView pv = last_patch();
  // The patch detector never tracks; the prior only breaks IPPE ties (continuity, gravity).
  // Lines first, the contour stage (h_contour.h) only when they fail: found by its regions
  // first, the real photo helipad-yolo image0040 (H 24 px) came out 25° tilted and 19 % short
  // in range (test_hmarker_realdata); by the lines, right.
  detector_->set_contour_enabled(false);
  const Detection* found = &detector_->detect(pv, prior);
  for (std::size_t i = 0; i < out.stage_ns.size(); ++i) {
    out.stage_ns[i] += found->stage_ns[i];
  }
  if (!found->found && contour_in_patch_) {
    detector_->set_contour_enabled(true);
    found = &detector_->detect(pv, prior);
    for (std::size_t i = 0; i < out.stage_ns.size(); ++i) {
      out.stage_ns[i] += found->stage_ns[i];
    }
  }
  const Detection& d = *found;
  if (!d.found) {
    out.reject = d.reject;
    out.refine = d.refine;
    return false;
  }
  double bx0 = 1e9, by0 = 1e9, bx1 = -1e9, by1 = -1e9;
  std::array<Vec2, 12> px{};
  for (int i = 0; i < 12; ++i) {
    const Vec2& mv = model_.vertex[static_cast<std::size_t>(i)];
    const Vec3 X = d.pose.R_CT * Vec3(mv.x(), mv.y(), 0) + d.pose.t_CT;
    const Vec2 q = camera_.project(X).value_or(Vec2::Zero());
    px[static_cast<std::size_t>(i)] = q;
    bx0 = std::min(bx0, q.x());
    by0 = std::min(by0, q.y());
    bx1 = std::max(bx1, q.x());
    by1 = std::max(by1, q.y());
  }
  // Pixel centres vs the blob's half-open integer box: the outline spans x0 − 0.5 … x1 − 0.5.
  const double ix = std::min(bx1, box.x1 - 0.5) - std::max(bx0, box.x0 - 0.5);
  const double iy = std::min(by1, box.y1 - 0.5) - std::max(by0, box.y0 - 0.5);
  const double inter = ix > 0 && iy > 0 ? ix * iy : 0;
  const double uni = (bx1 - bx0) * (by1 - by0) + double(box.width()) * box.height() - inter;
  if (!(uni > 0) || inter / uni < min_iou) {
    out.reject = Reject::kNoCandidate;
    return false;
  }
  const auto stage_ns = out.stage_ns;
  const ThresholdResult thr = out.threshold;
  out = d;
  out.stage_ns = stage_ns;
  out.threshold = thr;
  out.vertices_px = px;
  stats_.zoom = k;
  return true;
}

}  // namespace deckhand::hmarker
