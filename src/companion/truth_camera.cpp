#include "companion/truth_camera.h"

#include <algorithm>
#include <ctime>

#include "core/clock.h"
#include "render/renderer.h"

namespace deckhand::companion {

namespace {

class ProjectRenderer final : public TruthRenderer {
 public:
  ProjectRenderer(const CameraFile& camera, const TargetFile& target, const CameraMount& mount)
      : renderer_(camera, target), mount_(mount) {}
  void render(const Pose& mid, const Pose& end, std::uint64_t seed, int supersample,
              std::span<std::uint8_t> out) override {
    render::RenderRequest req;
    req.target_from_body = mid;
    req.target_from_body_end = end;
    req.mount = mount_;
    req.seed = seed;
    req.supersample = supersample;
    req.scene_seed = 1;
    req.noise = true;
    (void)renderer_.render_into(req, out);
  }
  std::size_t frame_bytes() const noexcept override { return renderer_.frame_bytes(); }

 private:
  render::Renderer renderer_;
  CameraMount mount_;
};

void nap_ns(std::int64_t ns) noexcept {
  timespec ts{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

}  // namespace

std::unique_ptr<TruthRenderer> make_project_renderer(const CameraFile& camera,
                                                     const TargetFile& target,
                                                     const CameraMount& mount) {
  return std::make_unique<ProjectRenderer>(camera, target, mount);
}

TruthFrameSource::TruthFrameSource(AutopilotLink& link, std::unique_ptr<TruthRenderer> renderer,
                                   const CameraFile& camera, const TruthCameraSettings& settings)
    : link_(link),
      renderer_(std::move(renderer)),
      s_(settings),
      width_(camera.model.width()),
      height_(camera.model.height()),
      format_(camera.model.pixel_format()),
      pool_(6, renderer_->frame_bytes()) {}

pipeline::SourcePoll TruthFrameSource::next(FrameRef& out, int timeout_ms) noexcept {
  pool_.reclaim([](std::uint32_t) {});
  const std::int64_t deadline = monotonic_ns() + timeout_ms * kNsPerMs;
  const auto period = static_cast<std::int64_t>(1e9 / s_.fps);
  Mailbox<TruthSample>& box = link_.truth_box();
  for (;;) {
    if (box.refresh() && box.latest().count != seen_) {
      const TruthSample& t = box.latest();
      seen_ = t.count;
      if (!have_origin_) {
        origin_ = {t.sim.lat_int, t.sim.lon_int, static_cast<double>(t.sim.alt)};
        have_origin_ = true;
      }
      if (t.t_remote_ns > 0 && t.t_remote_ns >= next_due_remote_) {
        next_due_remote_ = std::max(next_due_remote_ + period, t.t_remote_ns);
        const TruthState truth = truth_from_sim_state(t.sim, origin_, t.fix_NE);
        const Pose mid = target_from_body(truth, s_.target);
        const double height = -(truth.p_N(2) - s_.target.p_N(2));
        bool covered = false;
        if (s_.cover_below_m > 0 && !cover_done_ && height < s_.cover_below_m &&
            truth.v_N(2) > 0.1) {  // descending
          if (cover_until_remote_ < 0) {
            cover_until_remote_ = t.t_remote_ns + static_cast<std::int64_t>(s_.cover_s * 1e9);
            stats_.cover_started_height_m = height;
          }
        }
        if (cover_until_remote_ >= 0 && !cover_done_) {
          covered = t.t_remote_ns < cover_until_remote_;
          cover_done_ = !covered;
        }
        std::int64_t stamp = t.t_rx_ns;
        if (s_.late_below_m > 0 && late_left_ < 0 && height < s_.late_below_m &&
            truth.v_N(2) > 0.1) {
          late_left_ = s_.late_frames;
        }
        if (late_left_ > 0) {
          --late_left_;
          stamp -= static_cast<std::int64_t>(s_.late_s * 1e9);
          ++stats_.late;
        }
        const std::optional<std::uint32_t> slot = pool_.try_claim();
        if (!slot) {
          ++stats_.pool_exhausted;
          return pipeline::SourcePoll::kNone;
        }
        const std::span<std::uint8_t> mem = pool_.writable(*slot);
        if (covered) {
          std::fill(mem.begin(), mem.end(), std::uint8_t{0});
          ++stats_.covered;
        } else {
          const Pose end = target_from_body_after(truth, s_.target, 0.5 * s_.exposure_s);
          renderer_->render(mid, end, s_.seed * 1'000'003ULL + sequence_, s_.supersample, mem);
        }
        if (truth_log_ != nullptr) {
          FrameTruthRecord r;
          r.sequence = sequence_;
          r.t_capture_ns = stamp;
          r.t_B = truth.R_NB.transpose() * (s_.target.p_N - truth.p_N);
          r.p_N = truth.p_N;
          r.attitude = euler_from_rotation(truth.R_NB);
          r.covered = covered;
          truth_log_->append(r);
        }
        FrameInfo& info = pool_.writable_info(*slot);
        info.t_capture_ns = stamp;
        info.sequence = sequence_++;
        info.width = width_;
        info.height = height_;
        info.stride_bytes = renderer_->frame_bytes() / static_cast<std::size_t>(height_);
        info.used_bytes = renderer_->frame_bytes();
        info.format = format_;
        ++stats_.frames;
        out = pool_.lend(*slot);
        return pipeline::SourcePoll::kFrame;
      }
    }
    const std::int64_t now = monotonic_ns();
    if (now >= deadline) {
      return pipeline::SourcePoll::kNone;
    }
    nap_ns(std::min<std::int64_t>(2 * kNsPerMs, deadline - now));
  }
}

}  // namespace deckhand::companion
