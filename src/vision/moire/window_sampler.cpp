#include "vision/moire/window_sampler.h"

#include <algorithm>
#include <cmath>

#include "vision/moire/det_linalg.h"

namespace deckhand::moire {

namespace {

constexpr int kSaturatedCode = 250;  // full-range codes this close to 255 are clipped
constexpr int kSaturatedLuma = 232;  // limited-range luma: white is 235

std::int32_t to_q16(double px) {
  return static_cast<std::int32_t>(std::floor(px * 65536.0 + 0.5));  // floor is exact IEEE
}

template <SampleChannel kChannel, PixelFormat kFormat>
inline int code_at(const std::uint8_t* row, int x, const ChannelLut& lut) noexcept {
  if constexpr (kFormat == PixelFormat::kYuyv) {
    return lut.lin[row[2 * x]];
  } else if constexpr (kFormat == PixelFormat::kGrey) {
    return lut.lin[row[x]];
  } else {
    const std::uint8_t* p = row + 3 * x;
    if constexpr (kChannel == SampleChannel::kBandSum) {
      return lut.lin[p[0]] + lut.lin[p[1]] + lut.lin[p[2]];
    } else if constexpr (kChannel == SampleChannel::kGreen) {
      return lut.lin[p[1]];
    } else {
      return (77 * lut.lin[p[0]] + 150 * lut.lin[p[1]] + 29 * lut.lin[p[2]] + 128) >> 8;
    }
  }
}

template <PixelFormat kFormat>
inline bool clipped_at(const std::uint8_t* row, int x) noexcept {
  if constexpr (kFormat == PixelFormat::kYuyv) {
    return row[2 * x] >= kSaturatedLuma;
  } else if constexpr (kFormat == PixelFormat::kGrey) {
    return row[x] >= kSaturatedCode;
  } else {
    const std::uint8_t* p = row + 3 * x;
    return std::max({p[0], p[1], p[2]}) >= kSaturatedCode;
  }
}

template <SampleChannel kChannel, PixelFormat kFormat>
void sample_impl(const ImageView& image, const WindowPlan& plan, const ChannelLut& lut,
                 SegmentSums* out) noexcept {
  const int spl = plan.segments_per_line();
  for (int l = 0; l < plan.lines; ++l) {
    for (int k = 0; k < spl; ++k) {
      const auto idx = static_cast<std::size_t>(l * spl + k);
      const Knot& a = plan.at(l, k);
      const Knot& b = plan.at(l, k + 1);
      DftSums s;
      int sat = 0;
      out->sampled[idx] = a.inside && b.inside;
      if (!out->sampled[idx]) {
        out->sums[idx] = s;
        out->saturated[idx] = 0;
        continue;
      }
      const std::int32_t dx = b.x_q16 - a.x_q16, dy = b.y_q16 - a.y_q16;
      const std::int64_t dth = static_cast<std::int32_t>(b.theta - a.theta);
      for (int j = 0; j < kSegmentSamples; ++j) {
        const std::int32_t x = a.x_q16 + ((dx * j) >> kSegmentShift);
        const std::int32_t y = a.y_q16 + ((dy * j) >> kSegmentShift);
        const Turns th = a.theta + static_cast<Turns>((dth * j) >> kSegmentShift);
        const int xi = x >> 16, yi = y >> 16;
        const int fx = (x >> 8) & 255, fy = (y >> 8) & 255;
        const std::uint8_t* r0 = image.row(yi);
        const std::uint8_t* r1 = r0 + image.stride_bytes;
        // A clipped pixel says only "at least this bright": leave the sample out. Clipping hits
        // the fringe crests symmetrically, so the fit over the flanks stays unbiased.
        if (clipped_at<kFormat>(r0, xi) || clipped_at<kFormat>(r0, xi + 1) ||
            clipped_at<kFormat>(r1, xi) || clipped_at<kFormat>(r1, xi + 1)) {
          ++sat;
          continue;
        }
        const int c00 = code_at<kChannel, kFormat>(r0, xi, lut);
        const int c01 = code_at<kChannel, kFormat>(r0, xi + 1, lut);
        const int c10 = code_at<kChannel, kFormat>(r1, xi, lut);
        const int c11 = code_at<kChannel, kFormat>(r1, xi + 1, lut);
        const int top = c00 * (256 - fx) + c01 * fx;
        const int bot = c10 * (256 - fx) + c11 * fx;
        const int v = (top * (256 - fy) + bot * fy + (1 << 15)) >> 16;
        s.add(v, th);
      }
      out->sums[idx] = s;
      out->saturated[idx] = static_cast<std::uint16_t>(sat);
    }
  }
}

double code_double(const std::uint8_t* row, int x, PixelFormat f, SampleChannel ch, double gamma,
                   bool linearize) {
  auto lin = [&](int c) { return linear_from_code(c, gamma, linearize, f); };
  if (f == PixelFormat::kYuyv) {
    return lin(row[2 * x]);
  }
  if (f == PixelFormat::kGrey) {
    return lin(row[x]);
  }
  const std::uint8_t* p = row + 3 * x;
  switch (ch) {
    case SampleChannel::kBandSum: return lin(p[0]) + lin(p[1]) + lin(p[2]);
    case SampleChannel::kGreen: return lin(p[1]);
    case SampleChannel::kLuma: break;
  }
  return (77.0 * lin(p[0]) + 150.0 * lin(p[1]) + 29.0 * lin(p[2])) / 256.0;
}

bool clipped_any(const std::uint8_t* r0, const std::uint8_t* r1, int xi, PixelFormat f) {
  switch (f) {
    case PixelFormat::kYuyv:
      return clipped_at<PixelFormat::kYuyv>(r0, xi) || clipped_at<PixelFormat::kYuyv>(r0, xi + 1) ||
             clipped_at<PixelFormat::kYuyv>(r1, xi) || clipped_at<PixelFormat::kYuyv>(r1, xi + 1);
    case PixelFormat::kGrey:
      return clipped_at<PixelFormat::kGrey>(r0, xi) || clipped_at<PixelFormat::kGrey>(r0, xi + 1) ||
             clipped_at<PixelFormat::kGrey>(r1, xi) || clipped_at<PixelFormat::kGrey>(r1, xi + 1);
    case PixelFormat::kRgb24: break;
    case PixelFormat::kY16:
    case PixelFormat::kZ16: return false;  // never sampled: the estimator refuses them
  }
  return clipped_at<PixelFormat::kRgb24>(r0, xi) || clipped_at<PixelFormat::kRgb24>(r0, xi + 1) ||
         clipped_at<PixelFormat::kRgb24>(r1, xi) || clipped_at<PixelFormat::kRgb24>(r1, xi + 1);
}

}  // namespace

namespace {
double unit_from_code(int code, PixelFormat f) {
  const double u = f == PixelFormat::kYuyv ? (code - 16) / 219.0 : code / 255.0;
  return u < 0 ? 0.0 : (u > 1 ? 1.0 : u);
}
}  // namespace

ChannelLut ChannelLut::make(double gamma, bool linearize, PixelFormat format) {
  ChannelLut l;
  for (int i = 0; i < 256; ++i) {
    const double u = unit_from_code(i, format);
    const double v = (linearize ? det_pow_unit(u, gamma) : u) * 4095.0;
    l.lin[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(std::floor(v + 0.5));
  }
  return l;
}

double linear_from_code(int code, double gamma, bool linearize, PixelFormat format) {
  const double u = unit_from_code(code, format);
  return (linearize ? std::pow(u, gamma) : u) * 4095.0;
}

void build_window_plan(const CameraModel& camera, const CameraPoseCT& pose,
                       const MoireWindow& window, const WindowOptics& optics,
                       const PlanSettings& settings, WindowPlan* plan) {
  plan->valid = false;
  plan->lines = 0;
  plan->knots_per_line = 0;
  const int ax = window.axis == MoireAxis::kX ? 0 : 1, ac = 1 - ax;
  double s_lo = window.min_m[ax], s_hi = window.max_m[ax];
  double w_lo = window.min_m[ac], w_hi = window.max_m[ac];
  const Vec2 centre = (window.min_m + window.max_m) * 0.5;
  const Vec3 pc = mulv(pose.R_CT, Vec3(centre.x(), centre.y(), 0.0)) + pose.t_CT;
  if (!(pc.z() > 1e-3)) {
    return;
  }
  const double m_per_px = pc.z() / camera.intrinsics().fx;
  const double margin = settings.edge_margin_px * m_per_px;
  s_lo += margin;
  s_hi -= margin;
  w_lo += margin;
  w_hi -= margin;
  if (!(s_hi - s_lo > 8 * m_per_px) || !(w_hi - w_lo > 0)) {
    return;
  }
  const int lines = std::clamp(settings.lines, 1, kMaxLines);
  const double w_mid = 0.5 * (w_lo + w_hi);
  auto point = [&](double s, double w) { return ax == 0 ? Vec3(s, w, 0.0) : Vec3(w, s, 0.0); };
  double len_px = (s_hi - s_lo) / m_per_px;
  {
    const auto p0 = camera.project(mulv(pose.R_CT, point(s_lo, w_mid)) + pose.t_CT);
    const auto p1 = camera.project(mulv(pose.R_CT, point(s_hi, w_mid)) + pose.t_CT);
    if (p0 && p1) {
      const Vec2 d = *p1 - *p0;
      len_px = det_sqrt(d.x() * d.x() + d.y() * d.y());
    }
  }
  const double per_segment = std::max(0.25, settings.sample_spacing_px) * kSegmentSamples;
  const int max_seg = std::clamp(settings.max_segments_per_line, 2, kMaxKnotsPerLine - 1);
  const int nseg = std::clamp(static_cast<int>(std::ceil(len_px / per_segment)), 2, max_seg);
  plan->lines = lines;
  plan->knots_per_line = nseg + 1;
  const Vec3 c = pose.camera_in_target();
  const double xmax = camera.width() - 2, ymax = camera.height() - 2;
  for (int l = 0; l < lines; ++l) {
    const double w = w_lo + (l + 0.5) * (w_hi - w_lo) / lines;
    for (int k = 0; k <= nseg; ++k) {
      const double s = s_lo + (s_hi - s_lo) * k / nseg;
      const Vec3 q = point(s, w);
      const Vec3 p = mulv(pose.R_CT, q) + pose.t_CT;
      const auto idx = static_cast<std::size_t>(l * plan->knots_per_line + k);
      Knot& kn = plan->knot[idx];
      KnotGeometry& g = plan->geom[idx];
      g.ray_C = p;
      g.theta_rad = optics.phase(q - c);
      kn.theta = turns_from_rad(g.theta_rad);
      const auto px = camera.project(p);
      kn.inside = false;
      if (px) {
        g.pixel = *px;
        // Strictly inside so that x + 1 and y + 1 are valid pixels for every sample.
        kn.inside = px->x() >= 0 && px->y() >= 0 && px->x() < xmax && px->y() < ymax;
        kn.x_q16 = kn.inside ? to_q16(px->x()) : 0;
        kn.y_q16 = kn.inside ? to_q16(px->y()) : 0;
      }
    }
  }
  const Vec3 q0 = point(window.start_m, w_mid);
  plan->start_ray_C = mulv(pose.R_CT, q0) + pose.t_CT;
  plan->start_theta_rad = optics.phase(q0 - c);
  if (const auto px = camera.project(plan->start_ray_C)) {
    plan->start_pixel = *px;
  }
  plan->valid = true;
}

void sample_window_fixed(const ImageView& image, const WindowPlan& plan, SampleChannel channel,
                         const ChannelLut& lut, SegmentSums* out) noexcept {
  switch (image.format) {
    case PixelFormat::kYuyv:
      sample_impl<SampleChannel::kLuma, PixelFormat::kYuyv>(image, plan, lut, out);
      return;
    case PixelFormat::kGrey:
      sample_impl<SampleChannel::kLuma, PixelFormat::kGrey>(image, plan, lut, out);
      return;
    case PixelFormat::kRgb24:
      switch (channel) {
        case SampleChannel::kBandSum:
          sample_impl<SampleChannel::kBandSum, PixelFormat::kRgb24>(image, plan, lut, out);
          return;
        case SampleChannel::kGreen:
          sample_impl<SampleChannel::kGreen, PixelFormat::kRgb24>(image, plan, lut, out);
          return;
        case SampleChannel::kLuma:
          sample_impl<SampleChannel::kLuma, PixelFormat::kRgb24>(image, plan, lut, out);
          return;
      }
      return;
    case PixelFormat::kY16:
    case PixelFormat::kZ16: return;  // never sampled: the estimator refuses them
  }
}

void sample_window_double(const ImageView& image, const WindowPlan& plan, SampleChannel channel,
                          double gamma, bool linearize, SegmentSumsF* out) noexcept {
  const int spl = plan.segments_per_line();
  for (int l = 0; l < plan.lines; ++l) {
    for (int k = 0; k < spl; ++k) {
      const auto idx = static_cast<std::size_t>(l * spl + k);
      DftSumsF s;
      const Knot& ka = plan.at(l, k);
      const Knot& kb = plan.at(l, k + 1);
      if (ka.inside && kb.inside) {
        const KnotGeometry& a = plan.geom_at(l, k);
        const KnotGeometry& b = plan.geom_at(l, k + 1);
        for (int j = 0; j < kSegmentSamples; ++j) {
          const double t = static_cast<double>(j) / kSegmentSamples;
          const Vec2 p = a.pixel + (b.pixel - a.pixel) * t;
          const double th = a.theta_rad + (b.theta_rad - a.theta_rad) * t;
          const int xi = static_cast<int>(std::floor(p.x())),
                    yi = static_cast<int>(std::floor(p.y()));
          const double fx = p.x() - xi, fy = p.y() - yi;
          const std::uint8_t* r0 = image.row(yi);
          const std::uint8_t* r1 = r0 + image.stride_bytes;
          if (clipped_any(r0, r1, xi, image.format)) {
            continue;
          }
          const double v =
              (code_double(r0, xi, image.format, channel, gamma, linearize) * (1 - fx) +
               code_double(r0, xi + 1, image.format, channel, gamma, linearize) * fx) *
                  (1 - fy) +
              (code_double(r1, xi, image.format, channel, gamma, linearize) * (1 - fx) +
               code_double(r1, xi + 1, image.format, channel, gamma, linearize) * fx) *
                  fy;
          s.add(v, th);
        }
      }
      out->sums[idx] = s;
    }
  }
}

}  // namespace deckhand::moire
