#include "wiring/sitl_run.h"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>

#include "companion/autopilot_link.h"
#include "companion/companion_stages.h"
#include "companion/geodetic.h"
#include "companion/mission.h"
#include "companion/sighting_log.h"
#include "companion/truth_camera.h"
#include "config/daemon_config.h"
#include "core/clock.h"
#include "core/log.h"
#include "drivers/mavlink/make_link.h"
#include "geometry/camera_file.h"
#include "geometry/pose.h"
#include "pipeline/pipeline.h"
#include "replay/estimator_factory.h"
#include "targets/target_file.h"

namespace deckhand::wiring {
namespace {

void sitl_nap_ms(int ms) {
  timespec ts{0, static_cast<long>(ms) * 1'000'000L};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

volatile std::sig_atomic_t g_sitl_stop = 0;
void sitl_on_signal(int /*sig*/) {
  g_sitl_stop = 1;
}

double height_above(const companion::TruthState& t, const companion::TargetPlacement& p) {
  return -(t.p_N(2) - p.p_N(2));
}

}  // namespace

int run_sitl(const SitlOptions& o, SitlResult* result) {
  DaemonConfig config = default_daemon_config();
  replay::EstimatorSettings est_settings;
  if (o.config_path) {
    TomlDocument doc = TomlDocument::load(*o.config_path);
    TableReader root = doc.root();
    est_settings = replay::read_estimator_settings(root);
    config = read_daemon_config(root);
  }
  std::string why;
  const auto spec = parse_link_spec(o.autopilot, &why);
  if (!spec) {
    throw std::invalid_argument("--autopilot " + why);
  }
  const CameraFile camera = load_camera_file(o.camera_path);
  const TargetFile target = load_target_file(o.target_path);

  // The SITL shares the machine with deckhand: normal scheduling for every thread (a SCHED_FIFO
  // renderer would starve the simulator), no mlockall, arming without real-time is moot (the
  // autopilot flies).
  for (ThreadSpec& t : config.threads) {
    t.priority = 0;
    t.cpu = -1;
  }
  config.realtime.bench_mode = true;
  config.realtime.lock_memory = false;
  AutopilotConfig ap = config.autopilot;
  ap.enabled = true;
  ap.link = *spec;
  if (o.landing_target) {
    ap.landing_target = *o.landing_target;
  }
  if (const auto* h = std::get_if<HMarkerTarget>(&target.target)) {
    ap.target_size_m = 2.0 * h->ring_outer_radius_m;
  }
  config.autopilot = ap;
  config.imu.protocol = imu::ImuProtocol::kMavlink;
  config.ekf.imu_rate_hz = ap.imu_rate_hz;
  apply_companion_mode(config);

  LogDrainOptions lopt;
  lopt.max_level = config.log.level;
  LogDrain drain(lopt, stderr);
  std::unique_ptr<companion::ByteLink> transport = mavlink_link::make_link(ap.link);
  companion::AutopilotLink link(ap, *transport, &drain.make_channel("dh-mavlink"), true);

  companion::TruthCameraSettings cs;
  cs.fps = o.fps;
  cs.exposure_s = camera.sensor.exposure_s;
  cs.target.p_N = Vec3(o.target_n_m, o.target_e_m, 0.0);
  cs.target.yaw_rad = deg_to_rad(o.target_yaw_deg);
  cs.seed = o.seed;
  cs.cover_below_m = o.cover_below_m;
  cs.cover_s = o.cover_s;
  cs.late_below_m = o.late_below_m;
  const CameraMount mount = CameraMount::spec_default();
  auto frames = std::make_unique<companion::TruthFrameSource>(
      link, companion::make_project_renderer(camera, target, mount), camera, cs);
  companion::TruthFrameSource* frames_view = frames.get();
  companion::SightingTap tap(link);
  // Diagnostics, always on (a few hundred kB reserved): each frame's truth, each pose, the
  // truth track; the vision-against-truth line at the end (companion/sighting_log.h).
  constexpr std::size_t kDiagFrames = 8192;
  companion::FrameTruthLog frame_truth(kDiagFrames);
  companion::PoseLog pose_log(kDiagFrames);
  companion::TruthTrack truth_track(50 * 600);
  frames_view->set_truth_log(&frame_truth);
  companion::RecordingTap recording_tap(pose_log, o.truth_sensor ? nullptr : &tap);

  pipeline::PipelineOptions popt;
  pipeline::Pipeline pipe(config, popt, replay::make_estimator(camera, target, est_settings, mount),
                          std::move(frames), std::make_unique<companion::MavlinkImuSource>(link),
                          std::make_unique<companion::NoTrainerSink>(), drain);
  // With --truth-sensor the main thread is the sightings' one producer; the vision's poses are
  // still recorded.
  pipe.set_pose_tap(&recording_tap);
  std::uint64_t sim_seen = 0;
  std::int64_t next_truth_remote = 0;

  companion::MissionPlan plan;
  plan.takeoff_m = o.takeoff_m;
  plan.target_ne = Vec2(o.target_n_m, o.target_e_m);
  plan.approach_offset_m = o.approach_offset_m;
  plan.speedup = o.speedup;
  companion::Mission mission(plan);

  std::signal(SIGINT, sitl_on_signal);
  std::signal(SIGTERM, sitl_on_signal);
  const std::int64_t start = monotonic_ns();
  const std::string target_name = std::visit([](const auto& t) { return t.name; }, target.target);
  std::printf(
      "deckhand sitl: %s, camera %s, target %s at N %g E %g m, take-off %g m, approach "
      "%g m short, LANDING_TARGET %s, %g frames/s (simulated time)%s\n",
      ap.link.text.c_str(), camera.model.name().c_str(), target_name.c_str(), o.target_n_m,
      o.target_e_m, o.takeoff_m, o.approach_offset_m, to_string(ap.landing_target), o.fps,
      o.speedup > 0 ? (", SIM_SPEEDUP " + std::to_string(o.speedup)).c_str() : "");
  std::fflush(stdout);
  pipe.start();

  Mailbox<companion::AutopilotStatus>& box = link.status_box();
  companion::MissionPhase shown = companion::MissionPhase::kWaitLink;
  std::uint64_t texts_seen = 0;
  bool have_origin = false;
  companion::GeoOrigin origin;
  bool dropped = false;
  const char* failure = nullptr;
  double land_started_s = -1.0;
  // The autopilot's own attitude (ATTITUDE) against the SITL's truth during LAND: ArduPilot
  // turns a BODY_FRD sighting into NED with its attitude, so its tilt error times the height is
  // a touchdown error deckhand's vision cannot see.
  double att_n = 0.0;
  Vec2 att_sum = Vec2::Zero();
  Vec2 att_sq = Vec2::Zero();
  double next_track_m = 1e9;  // the truth's offset from the target, printed every 0.5 m of LAND
  for (;;) {
    sitl_nap_ms(20);
    const std::int64_t now = monotonic_ns();
    const double t_s = static_cast<double>(now - start) * 1e-9;
    (void)box.refresh();
    const companion::AutopilotStatus& s = box.latest();
    if (s.counters.statustexts_in != texts_seen) {
      texts_seen = s.counters.statustexts_in;
      std::printf("%7.2f autopilot: %.*s\n", t_s, static_cast<int>(s.last_text.view().size()),
                  s.last_text.view().data());
    }
    if (!have_origin && s.have_sim) {
      origin = {s.sim.lat_int, s.sim.lon_int, static_cast<double>(s.sim.alt)};
      have_origin = true;
    }
    if (have_origin && s.sim_count != sim_seen) {
      sim_seen = s.sim_count;
      if (shown == companion::MissionPhase::kLand && s.attitude.time_boot_ms != 0) {
        const Vec2 d(wrap_pi(s.attitude.roll - s.sim.roll),
                     wrap_pi(s.attitude.pitch - s.sim.pitch));
        att_n += 1.0;
        att_sum += d;
        att_sq += d.cwiseProduct(d);
      }
      const companion::TruthState truth =
          companion::truth_from_sim_state(s.sim, origin, s.sim_fix_NE);
      truth_track.append({s.sim_rx_ns, truth.p_N, euler_from_rotation(truth.R_NB)});
      const double h = height_above(truth, cs.target);
      if (shown == companion::MissionPhase::kLand && h < next_track_m) {
        next_track_m = std::floor(h / 0.5) * 0.5;
        const Vec3 off = truth.p_N - cs.target.p_N;
        std::printf("%7.2f sitl: descent at %.2f m: north %+.3f east %+.3f m from the target\n",
                    t_s, h, off(0), off(1));
      }
    }
    const companion::MissionPhase phase = mission.step(
        s, now, [&](const companion::OutgoingCommand& c) { (void)link.offer_command(c); });
    if (phase != shown) {
      shown = phase;
      std::printf("%7.2f sitl: %s (clock rate %.3f, offset %.3f s, rtt %.1f ms)\n", t_s,
                  companion::to_string(phase), s.clock_rate,
                  static_cast<double>(s.clock_offset_ns) * 1e-9, s.round_trip_s * 1e3);
      if (phase == companion::MissionPhase::kLand) {
        land_started_s = t_s;
      }
    }
    std::fflush(stdout);
    if (have_origin && s.have_sim && o.drop_link_below_m > 0 && !dropped &&
        phase == companion::MissionPhase::kLand) {
      const companion::TruthState truth =
          companion::truth_from_sim_state(s.sim, origin, s.sim_fix_NE);
      if (height_above(truth, cs.target) < o.drop_link_below_m && truth.v_N(2) > 0.1) {
        dropped = true;
        std::printf("%7.2f sitl: fault: link dropped for %g s at %.2f m\n", t_s, o.drop_link_s,
                    height_above(truth, cs.target));
        link.request_drop(o.drop_link_s);
      }
    }
    if (o.truth_sensor && have_origin && s.have_sim && s.clock_valid) {
      const std::int64_t remote = now + s.clock_offset_ns;  // rate: only the spacing matters
      if (remote >= next_truth_remote) {
        next_truth_remote = remote + static_cast<std::int64_t>(1e9 / o.fps / s.clock_rate);
        const companion::TruthState truth =
            companion::truth_from_sim_state(s.sim, origin, s.sim_fix_NE);
        companion::Sighting sg;
        sg.t_capture_ns = s.sim_rx_ns;  // the truth's own instant
        sg.t_B = truth.R_NB.transpose() * (cs.target.p_N - truth.p_N);
        (void)link.offer_sighting(sg);
      }
    }
    if (phase == companion::MissionPhase::kLanded) {
      break;
    }
    if (phase == companion::MissionPhase::kFailed) {
      failure = mission.failure();
      break;
    }
    if (g_sitl_stop != 0) {
      failure = "interrupted";
      break;
    }
    if (phase == companion::MissionPhase::kWaitLink && t_s > 30.0 && !s.heartbeat_ok) {
      failure = s.transport_open
                    ? "no HEARTBEAT from the autopilot within 30 s"
                    : "the autopilot link did not open within 30 s (is the SITL running?)";
      break;
    }
    if (t_s > o.duration_s) {
      failure = "--duration reached before the landing";
      break;
    }
  }
  pipe.stop();
  (void)box.refresh();
  const companion::AutopilotStatus& s = box.latest();
  const pipeline::PipelineReport& r = pipe.report();
  const companion::TruthCameraStats& fs = frames_view->stats();
  std::printf(
      "link: frames in %llu out %llu, crc errors %llu, heartbeat losses %llu regains %llu, "
      "opens %llu\n",
      static_cast<unsigned long long>(s.counters.frames_in),
      static_cast<unsigned long long>(s.counters.frames_out),
      static_cast<unsigned long long>(s.parser.crc_errors),
      static_cast<unsigned long long>(s.counters.heartbeat_losses),
      static_cast<unsigned long long>(s.counters.heartbeat_regains),
      static_cast<unsigned long long>(s.counters.reopens));
  std::printf("clock: rate %.5f (drift %.0f ppm), offset %.6f s, round trip %.2f ms, steps %llu\n",
              s.clock_rate, s.clock_drift_ppm, static_cast<double>(s.clock_offset_ns) * 1e-9,
              s.round_trip_s * 1e3, static_cast<unsigned long long>(s.clock_steps));
  std::printf(
      "camera: frames %llu (covered %llu, late %llu), poses %llu; LANDING_TARGET sent %llu, "
      "refused stale %llu, unordered %llu, unusable %llu; imu samples %llu\n",
      static_cast<unsigned long long>(fs.frames), static_cast<unsigned long long>(fs.covered),
      static_cast<unsigned long long>(fs.late), static_cast<unsigned long long>(r.poses_ok),
      static_cast<unsigned long long>(s.counters.landing_targets),
      static_cast<unsigned long long>(s.counters.stale_sightings),
      static_cast<unsigned long long>(s.counters.unordered_sightings),
      static_cast<unsigned long long>(s.counters.unusable_sightings),
      static_cast<unsigned long long>(s.counters.imu_samples));
  std::printf("latency: capture->pose p50 %.1f ms p99 %.1f ms (wall clock)\n",
              static_cast<double>(r.capture_to_pose.quantile_ns(0.5)) * 1e-6,
              static_cast<double>(r.capture_to_pose.quantile_ns(0.99)) * 1e-6);
  if (att_n > 1.0) {
    const Vec2 mean = att_sum / att_n;
    const Vec2 sd = (att_sq / att_n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
    std::printf(
        "autopilot attitude vs truth in LAND: roll %+.3f deg (sd %.3f), pitch %+.3f deg (sd %.3f) "
        "over %.0f samples\n",
        rad_to_deg(mean(0)), rad_to_deg(sd(0)), rad_to_deg(mean(1)), rad_to_deg(sd(1)), att_n);
  }
  const companion::SightingSummary d = companion::summarize_sightings(
      frame_truth, pose_log, truth_track, cs.target.p_N, o.plnd_lag_s, -1.0);
  std::printf(
      "vision vs truth at capture: %zu poses, angle_x %+.2f mrad (sd %.2f), angle_y %+.2f mrad "
      "(sd %.2f); body FRD x %+.1f y %+.1f z %+.1f mm (sd %.1f %.1f %.1f)\n",
      d.poses, d.mean_dax_mrad, d.sd_dax_mrad, d.mean_day_mrad, d.sd_day_mrad, d.mean_dB_m(0) * 1e3,
      d.mean_dB_m(1) * 1e3, d.mean_dB_m(2) * 1e3, d.sd_dB_m(0) * 1e3, d.sd_dB_m(1) * 1e3,
      d.sd_dB_m(2) * 1e3);
  std::printf(
      "target as the autopilot infers it (PLND_LAG %g s): N %+.1f E %+.1f mm (sd %.1f %.1f) over "
      "%zu poses; at the true capture time N %+.1f E %+.1f mm; capture->pose mean %.1f ms p50 "
      "%.1f ms\n",
      o.plnd_lag_s, d.mean_implied_N_m(0) * 1e3, d.mean_implied_N_m(1) * 1e3,
      d.sd_implied_N_m(0) * 1e3, d.sd_implied_N_m(1) * 1e3, d.implied,
      d.mean_implied_zero_lag_N_m(0) * 1e3, d.mean_implied_zero_lag_N_m(1) * 1e3,
      d.mean_latency_s * 1e3, d.p50_latency_s * 1e3);
  if (result != nullptr) {
    result->diag_csv = companion::format_sighting_csv(frame_truth, pose_log, truth_track,
                                                      cs.target.p_N, o.plnd_lag_s);
  }
  if (failure != nullptr) {
    std::printf("deckhand sitl: FAILED in phase %s: %s\n", companion::to_string(mission.phase()),
                failure);
    return 1;
  }
  const companion::TruthState truth = companion::truth_from_sim_state(s.sim, origin, s.sim_fix_NE);
  const Vec2 miss = truth.p_N.head<2>() - cs.target.p_N.head<2>();
  const double wall = static_cast<double>(monotonic_ns() - start) * 1e-9;
  std::printf(
      "touchdown: %.4f m from the target centre (north %+.4f m, east %+.4f m); landed %.1f s "
      "after LAND, flight %.1f s wall clock\n",
      miss.norm(), miss(0), miss(1), wall - land_started_s, wall);
  std::printf("touchdown_m=%.4f\n", miss.norm());
  return 0;
}

}  // namespace deckhand::wiring
