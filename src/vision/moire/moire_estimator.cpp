#include "vision/moire/moire_estimator.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/clock.h"
#include "vision/moire/det_linalg.h"
#include "vision/moire/pose_covariance.h"

namespace deckhand::moire {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 2.0 * kDetPi;

constexpr std::array<std::string_view, kColCount> kColumnNames{
    "lights",       "init_source",  "att_x_src",    "att_y_src",    "phase_fx_rad",  "wrap_fx",
    "phase_cx_rad", "wrap_cx",      "phase_fy_rad", "wrap_fy",      "phase_cy_rad",  "wrap_cy",
    "phase_px_rad", "phase_py_rad", "z_eq1_m",      "yaw_eq17_deg", "x_eq10_m",      "y_eq10_m",
    "pnp_x_m",      "pnp_y_m",      "pnp_z_m",      "pnp_roll_deg", "pnp_pitch_deg", "pnp_yaw_deg",
    "light_rms_px", "xcheck_sigmas"};
constexpr std::array<std::string_view, 5> kStageNames{"lights", "pose", "sample", "dft",
                                                      "attitude"};
enum Stage { kStageLights, kStagePose, kStageSample, kStageDft, kStageAttitude };

constexpr double rad2deg(double r) {
  return r * (180.0 / kDetPi);
}

// The detector looks for the target's own light colour (a nested cell's are blue).
LightDetectorSettings lights_of(const MoireSettings& set, const MoireTarget& target) {
  LightDetectorSettings l = set.lights;
  l.colour = target.light_colour;
  return l;
}

}  // namespace

struct MoireEstimator::State {
  CameraModel camera;
  SensorModel sensor;
  MoireTarget target;
  CameraMount mount;
  Pose camera_from_body;
  MoireSettings settings;
  LightDetector detector;
  ChannelLut lut;
  std::array<const MoireWindow*, kWindowCount> windows{};
  std::array<WindowOptics, kWindowCount> optics{};
  PaperUnwrapper paper_x;
  PaperUnwrapper paper_y;
  std::array<Vec2, kLightCount> layout;
  double light_span_m;  // mean of |BC| and |CD|: the lights' lever arm for tilt and yaw (σ)
  Detail detail;

  VisionMeasurement solve(const ImageView& image, std::uint64_t frame, std::int64_t t_capture_ns,
                          const HistoryPrior& prior, bool fine_wrap_from_lights);
  void forget_history();

  // Tracking state.
  bool have_history = false;
  int frames_lost = 0;
  IdentifiedLights last_lights;
  CameraPoseCT last_camera;
  std::array<double, 2> last_principal_phase{kNaN, kNaN};
  std::int64_t last_t_ns = 0;
  // The IMU's attitude (set_attitude_hint): not history — another sensor, checked per frame.
  bool have_hint = false;
  EulerZyx hint;
  std::int64_t hint_t_ns = 0;

  // The coarse wraps' tilt prior (R_TC): the lights' tilt, or with a fresh IMU hint that
  // agrees with it, their inverse-variance mean. False when the hint took no part.
  bool tilt_prior(const CameraPoseCT& pnp_camera, const Mat6& cov_pnp, std::int64_t t_ns,
                  Mat3* R_prior, double* var_imu) const;

  State(const CameraModel& cam, const SensorModel& sen, const MoireTarget& tgt,
        const CameraMount& mnt, const MoireSettings& set, std::array<const MoireWindow*, 4> w,
        std::array<WindowOptics, 4> o)
      : camera(cam),
        sensor(sen),
        target(tgt),
        mount(mnt),
        camera_from_body(invert(mnt.body_from_camera)),
        settings(set),
        detector(cam.width(), cam.height(), cam.pixel_format(), lights_of(set, tgt)),
        lut(ChannelLut::make(sen.gamma, set.linearize_gamma, cam.pixel_format())),
        windows(w),
        optics(o),
        paper_x(o[kFx], w[kFx]->start_m, o[kCx], w[kCx]->start_m),
        paper_y(o[kFy], w[kFy]->start_m, o[kCy], w[kCy]->start_m),
        layout(light_layout(tgt)),
        light_span_m(0.5 * ((tgt.lights[2].position_m - tgt.lights[1].position_m).norm() +
                            (tgt.lights[3].position_m - tgt.lights[2].position_m).norm())) {}
};

namespace {

std::array<const MoireWindow*, 4> find_windows(const MoireTarget& t) {
  std::array<const MoireWindow*, 4> w{};
  for (int i = 0; i < kWindowCount; ++i) {
    w[static_cast<std::size_t>(i)] = t.window(kWindowNames[static_cast<std::size_t>(i)]);
    if (w[static_cast<std::size_t>(i)] == nullptr) {
      throw std::invalid_argument(std::string("moire target ") + t.name + " has no window " +
                                  kWindowNames[static_cast<std::size_t>(i)]);
    }
  }
  return w;
}

std::array<WindowOptics, 4> make_optics(const MoireTarget& t,
                                        const std::array<const MoireWindow*, 4>& w,
                                        RefractionModel m) {
  std::array<WindowOptics, 4> o{};
  for (int i = 0; i < kWindowCount; ++i) {
    o[static_cast<std::size_t>(i)] = window_optics(t, *w[static_cast<std::size_t>(i)], m);
  }
  return o;
}

}  // namespace

MoireEstimator::MoireEstimator(const CameraModel& camera, const SensorModel& sensor,
                               const MoireTarget& target, const CameraMount& mount,
                               const MoireSettings& settings) {
  if (camera.pixel_format() == PixelFormat::kGrey) {
    throw std::invalid_argument(
        "the moire estimator needs colour (YUYV or RGB24) to see the red lights; camera " +
        camera.name() + " is GREY");
  }
  const auto w = find_windows(target);
  s_ = std::make_unique<State>(camera, sensor, target, mount, settings, w,
                               make_optics(target, w, settings.refraction));
  // The windows the estimator reads are its own copy's: the caller's target may not outlive it
  // (ASan: a nested rig built the estimator from a local TargetFile).
  s_->windows = find_windows(s_->target);
}

MoireEstimator::~MoireEstimator() = default;

const MoireEstimator::Detail& MoireEstimator::detail() const noexcept {
  return s_->detail;
}
const MoireSettings& MoireEstimator::settings() const noexcept {
  return s_->settings;
}
const CameraModel& MoireEstimator::camera() const noexcept {
  return s_->camera;
}
const std::array<WindowOptics, kWindowCount>& MoireEstimator::optics() const noexcept {
  return s_->optics;
}

std::span<const std::string_view> MoireEstimator::extra_column_names() const {
  return kColumnNames;
}
std::span<const std::string_view> MoireEstimator::stage_names() const {
  return kStageNames;
}

void MoireEstimator::State::forget_history() {
  have_history = false;
  frames_lost = 0;
  last_principal_phase = {kNaN, kNaN};
  paper_x.reset();
  paper_y.reset();
}

void MoireEstimator::reset() {
  s_->forget_history();
}

bool MoireEstimator::wants_attitude_hint() const {
  return s_->settings.mode == MoireMode::kMoire && s_->settings.imu_tilt_sigma_rad > 0.0;
}

void MoireEstimator::set_attitude_hint(const EulerZyx& imu_attitude, std::int64_t t_ns) {
  s_->hint = imu_attitude;
  s_->hint_t_ns = t_ns;
  s_->have_hint = true;
}

VisionMeasurement MoireEstimator::process(const ImageView& image, std::uint64_t frame,
                                          std::int64_t t_capture_ns) {
  State& s = *s_;
  const MoireSettings& set = s.settings;
  HistoryPrior prior;
  if (s.have_history) {
    HistoryInputs in;
    in.last_lights = &s.last_lights;
    in.last_camera = s.last_camera;
    in.last_t_ns = s.last_t_ns;
    in.layout = s.layout;
    in.fine_wavelength_m = s.optics[kFx].wavelength_m;
    in.gap_m = s.target.gap_m;
    in.index = s.target.refractive_index;
    in.roi_margin_px = set.roi_margin_px;
    in.roi_margin_frac = set.roi_margin_frac;
    prior = assess_history(in, set.motion, s.camera, t_capture_ns);
    if (!prior.usable) {
      s.forget_history();  // past its validity: this is a first frame
    }
  }
  VisionMeasurement m = s.solve(image, frame, t_capture_ns, prior, false);
  // The cross-check: the moiré pose against the lights-only PnP pose, each with its own σ. A
  // disagreement is resolved from the frame — again with no history if history took part, then
  // with the fine wraps from the lights instead of the coarse gratings — or the frame is lost.
  if (m.ok() && !s.detail.check.agree) {
    const std::int64_t spent = m.stage_ns[kStageAttitude];
    const bool used_history = s.detail.used_history;
    const HistoryPrior none;
    bool resolved = false;
    for (int attempt = used_history ? 0 : 1; attempt < 2 && !resolved; ++attempt) {
      VisionMeasurement r = s.solve(image, frame, t_capture_ns, none, attempt == 1);
      resolved = r.ok() && s.detail.check.agree;
      if (resolved) {
        r.stage_ns[kStageAttitude] += spent;
        m = r;
      }
    }
    if (resolved) {
      m.flags |= kFlagCrossCheckResolved;
    } else {
      m.status = VisionStatus::kLost;
      m.flags |= kFlagCrossCheckFailed;
      s.detail.ok = false;
    }
  }
  if (prior.had_history && !prior.usable) {
    m.flags |= kFlagHistoryDropped;
  }
  s.detail.prior = prior;
  if (!m.ok()) {
    if (++s.frames_lost > set.history_frames) {
      s.forget_history();
    }
    return m;
  }
  // ---- tracking state ----
  const Detail& d = s.detail;
  s.have_history = true;
  s.frames_lost = 0;
  s.last_lights = d.lights;
  s.last_camera = d.camera;
  s.last_t_ns = t_capture_ns;
  for (int a = 0; a < 2; ++a) {
    s.last_principal_phase[static_cast<std::size_t>(a)] =
        (set.mode == MoireMode::kMoire &&
         d.source[static_cast<std::size_t>(a)] == AttitudeSource::kFine)
            ? d.principal_phase[static_cast<std::size_t>(a)]
            : kNaN;
  }
  return m;
}

bool MoireEstimator::State::tilt_prior(const CameraPoseCT& pnp_camera, const Mat6& cov_pnp,
                                       std::int64_t t_ns, Mat3* R_prior,
                                       double* var_imu_out) const {
  if (!have_hint || !(settings.imu_tilt_sigma_rad > 0.0)) {
    return false;
  }
  const double age_s = det_abs(static_cast<double>(t_ns - hint_t_ns) * 1e-9);
  if (age_s > settings.imu_hint_max_age_s) {
    return false;
  }
  const double turn = settings.motion.max_rotation_rad(age_s);
  const double var_imu = settings.imu_tilt_sigma_rad * settings.imu_tilt_sigma_rad + turn * turn;
  const Pose T_B =
      compose(Pose{pnp_camera.R_TC(), pnp_camera.camera_in_target()}, camera_from_body);
  EulerZyx e = det_euler_from_rotation(T_B.R);
  const std::array<double, 2> lights{e.roll_rad, e.pitch_rad};
  const std::array<double, 2> imu{hint.roll_rad, hint.pitch_rad};
  std::array<double, 2> mean{};
  for (std::size_t a = 0; a < 2; ++a) {
    const double var_lights = cov_pnp[3 + a][3 + a];
    if (!(var_lights > 0.0)) {
      return false;
    }
    const double diff = det_wrap_pi(imu[a] - lights[a]);
    // Beyond 4σ of the two (the lights' σ with the hotspots' bias) the hint is not this
    // frame's (a tilted board, a wrong unit): the frame's own evidence wins. A hint inside the
    // gate but still not the board's is caught by the cross-check against the lights alone.
    if (diff * diff > 16.0 * (var_lights + var_imu)) {
      return false;
    }
    mean[a] = lights[a] + diff * (var_lights / (var_lights + var_imu));
  }
  e.roll_rad = mean[0];
  e.pitch_rad = mean[1];
  *R_prior = mul3(det_rotation_from_euler(e), transpose3(camera_from_body.R));
  *var_imu_out = var_imu;
  return true;
}

VisionMeasurement MoireEstimator::State::solve(const ImageView& image, std::uint64_t frame,
                                               std::int64_t t_capture_ns, const HistoryPrior& prior,
                                               bool fine_wrap_from_lights) {
  State& s = *this;
  Detail& d = s.detail;
  const MoireSettings& set = s.settings;
  VisionMeasurement m;
  m.source = VisionSource::kMoire;
  m.frame = frame;
  m.t_capture_ns = t_capture_ns;
  m.extra.fill(kNaN);
  d.ok = false;
  d.blob_count = 0;
  d.lights = IdentifiedLights{};
  for (auto& p : d.phases) {
    p.valid = false;
  }
  for (auto& p : d.plans) {
    p.valid = false;
  }
  d.source = {AttitudeSource::kLights, AttitudeSource::kLights};
  d.paper_valid = {false, false};
  d.principal_phase = {kNaN, kNaN};
  std::int64_t t_stage = monotonic_ns();
  auto stage_done = [&](Stage st) {
    const std::int64_t now = monotonic_ns();
    m.stage_ns[static_cast<std::size_t>(st)] = now - t_stage;
    t_stage = now;
  };
  d.used_history = false;
  d.branch_from_fringes = false;
  d.check = CrossCheck{};
  auto lose = [&]() {
    m.status = VisionStatus::kLost;
    return m;
  };
  if (image.width != s.camera.width() || image.height != s.camera.height() ||
      image.format != s.camera.pixel_format() || !image.valid()) {
    return lose();
  }

  // ---- lights ----
  // History is a prior: the search region and the carried labels only inside their validity.
  const IdentifiedLights* prev = prior.labels ? &s.last_lights : nullptr;
  IdentifySettings ids = set.identify;
  ids.gate_px = prior.motion_px;
  bool identified = false;
  if (set.tracking && prior.usable) {
    d.blob_count = s.detector.detect(image, prior.roi, d.blobs);
    m.flags |= kFlagTracking;
    identified = identify_lights(std::span<const LightBlob>(d.blobs.data(), d.blob_count), s.camera,
                                 s.layout, prev, ids, &d.lights);
    // Only all five well inside the region match what the full frame gives (a blob the region
    // cuts has a cut centroid): else search the full frame.
    identified = identified && d.lights.count == kLightCount;
    for (int l = 0; l < kLightCount && identified; ++l) {
      const int bi = d.lights.blob_index[static_cast<std::size_t>(l)];
      const PixelRect& bx = d.blobs[static_cast<std::size_t>(bi)].box;
      constexpr int kInside = 4;
      identified = bx.x0 - kInside >= prior.roi.x0 && bx.y0 - kInside >= prior.roi.y0 &&
                   bx.x1 + kInside <= prior.roi.x1 && bx.y1 + kInside <= prior.roi.y1;
    }
  }
  if (!identified) {
    if ((m.flags & kFlagTracking) != 0) {
      m.flags |= kMoireFlagFullSearch;
    }
    d.blob_count = s.detector.detect(image, s.detector.full_frame(), d.blobs);
    identified = identify_lights(std::span<const LightBlob>(d.blobs.data(), d.blob_count), s.camera,
                                 s.layout, prev, ids, &d.lights);
  }
  stage_done(kStageLights);
  m.extra[kColLights] = identified ? d.lights.count : 0;
  if (!identified) {
    return lose();
  }
  d.used_history = d.used_history || d.lights.from_history;
  if (d.lights.count < kLightCount) {
    m.flags |= kFlagLightMissing;
  }
  for (int b = 0; b < d.blob_count; ++b) {
    if (d.blobs[static_cast<std::size_t>(b)].touches_border) {
      m.flags |= kFlagPartialTarget;
    }
  }

  // ---- pose from the lights ----
  PlanarPoints pts;
  for (int i = 0; i < kLightCount; ++i) {
    if (d.lights.present[static_cast<std::size_t>(i)]) {
      pts.add(s.target.lights[static_cast<std::size_t>(i)].position_m,
              d.lights.normalized[static_cast<std::size_t>(i)]);
    }
  }
  // Four points fit either minimum of the planar ambiguity (solve_planar_pnp says so): below,
  // continuity decides only inside its validity, else the fringes, else the frame is lost.
  d.pnp = solve_planar_pnp(pts);
  const double f = s.camera.intrinsics().fx;
  if (!d.pnp.ok || d.pnp.rms_residual_n * f > set.max_light_residual_px) {
    stage_done(kStagePose);
    return lose();
  }
  m.extra[kColLightRms] = d.pnp.rms_residual_n * f;
  // Paper eq. 1 over BC, CD, ED, EB and eq. 17 from EB and DC (image directions, in body axes).
  {
    PlanarPoints all;
    std::array<int, 5> at{{-1, -1, -1, -1, -1}};
    for (int i = 0; i < kLightCount; ++i) {
      if (d.lights.present[static_cast<std::size_t>(i)]) {
        at[static_cast<std::size_t>(i)] = all.count;
        all.add(s.target.lights[static_cast<std::size_t>(i)].position_m,
                d.lights.normalized[static_cast<std::size_t>(i)]);
      }
    }
    std::array<int, 8> edges{};
    int ne = 0;
    const int pairs[4][2] = {{1, 2}, {2, 3}, {4, 3}, {4, 1}};  // BC, CD, ED, EB
    for (const auto& p : pairs) {
      if (at[static_cast<std::size_t>(p[0])] >= 0 && at[static_cast<std::size_t>(p[1])] >= 0) {
        edges[static_cast<std::size_t>(2 * ne)] = at[static_cast<std::size_t>(p[0])];
        edges[static_cast<std::size_t>(2 * ne + 1)] = at[static_cast<std::size_t>(p[1])];
        ++ne;
      }
    }
    d.altitude_eq1_m = altitude_similar_triangles(all, edges, ne);
    // Yaw: the target's +x (E→B, D→C) seen in the image, expressed in body axes.
    double sx = 0, sy = 0;
    const int lines[2][2] = {{4, 1}, {3, 2}};  // E→B, D→C
    for (const auto& l : lines) {
      if (d.lights.present[static_cast<std::size_t>(l[0])] &&
          d.lights.present[static_cast<std::size_t>(l[1])]) {
        const Vec2 dir = d.lights.normalized[static_cast<std::size_t>(l[1])] -
                         d.lights.normalized[static_cast<std::size_t>(l[0])];
        const Vec3 dir_B = mulv(s.mount.body_from_camera.R, Vec3(dir.x(), dir.y(), 0.0));
        const double len = det_sqrt(dir_B.x() * dir_B.x() + dir_B.y() * dir_B.y());
        if (len > 0) {
          sx += dir_B.x() / len;
          sy += dir_B.y() / len;
        }
      }
    }
    // T's x axis appears in B at angle −yaw (SPEC §1 level case).
    d.yaw_eq17_rad = (sx != 0 || sy != 0) ? -det_atan2(sy, sx) : kNaN;
    m.extra[kColZEq1] = -d.altitude_eq1_m;
    m.extra[kColYawEq17] = rad2deg(d.yaw_eq17_rad);
  }
  // The planar ambiguity of four lights: continuity decides, else the fringes (a wrong pose puts
  // the sample lines off the windows), else the frame is lost rather than guessed.
  auto measure_windows = [&](const CameraPoseCT& pose) {
    double score = 0;
    for (int w = 0; w < kWindowCount; ++w) {
      const auto k = static_cast<std::size_t>(w);
      build_window_plan(s.camera, pose, *s.windows[k], s.optics[k], set.plan, &d.plans[k]);
      sample_window_fixed(image, d.plans[k], set.channel, s.lut, &d.sums[k]);
      measure_window_phase(d.plans[k], d.sums[k], set.phase, &d.phases[k]);
      const WindowPhase& p = d.phases[k];
      if (p.valid && p.residual_rms > 0 && p.segments_inside > 0) {
        score += p.amplitude / p.residual_rms * p.segments_kept / p.segments_inside;
      }
    }
    return score;
  };
  bool windows_measured = false;
  if (d.pnp.ambiguous) {
    // The frame's evidence first: the fringes (a wrong branch puts the sample lines off the
    // windows); continuity only where the fringes say nothing and the prior is valid.
    m.flags |= kMoireFlagAmbiguousLights;
    double first_score = 0, alt_score = 0;
    const CameraPoseCT first = d.pnp.pose;
    if (set.mode == MoireMode::kMoire) {
      alt_score = measure_windows(d.pnp.alternative);
      first_score = measure_windows(first);
    }
    if (alt_score > 0 || first_score > 0) {
      // Decisive only: the wrong branch can put sample lines on parts of real windows.
      const double hi = alt_score > first_score ? alt_score : first_score;
      const double lo = alt_score > first_score ? first_score : alt_score;
      if (hi < 1.5 * lo) {
        stage_done(kStagePose);
        return lose();
      }
      d.branch_from_fringes = true;
      if (alt_score > first_score) {
        d.pnp.pose = d.pnp.alternative;
      } else {
        windows_measured = true;  // the arrays hold the chosen pose's windows
      }
    } else if (branch_within_prior(prior, d.pnp.pose, d.pnp.alternative)) {
      d.used_history = true;
      const Vec3 last = s.last_camera.camera_in_target();
      const Vec3 da = d.pnp.pose.camera_in_target() - last;
      const Vec3 db = d.pnp.alternative.camera_in_target() - last;
      if (dot3(db, db) < dot3(da, da)) {
        d.pnp.pose = d.pnp.alternative;
      }
    } else {
      stage_done(kStagePose);
      return lose();
    }
  }
  const CameraPoseCT pnp_camera = d.pnp.pose;
  {
    const Pose T_C{pnp_camera.R_TC(), pnp_camera.camera_in_target()};
    const Pose T_B = compose(T_C, s.camera_from_body);
    const EulerZyx e = det_euler_from_rotation(T_B.R);
    m.extra[kColPnpX] = T_B.p.x();
    m.extra[kColPnpY] = T_B.p.y();
    m.extra[kColPnpZ] = T_B.p.z();
    m.extra[kColPnpRoll] = rad2deg(e.roll_rad);
    m.extra[kColPnpPitch] = rad2deg(e.pitch_rad);
    m.extra[kColPnpYaw] = rad2deg(e.yaw_rad);
  }
  m.extra[kColInitSource] = static_cast<double>(
      d.pnp.init == PnpInit::kHomography ? InitSource::kPlanarPnp : InitSource::kPaperEq1Eq17);
  stage_done(kStagePose);

  // Lights-only PnP: the centroid noise measured from its own residual (pooled with the prior).
  const SigmaModel& sm = set.sigma;
  const double sigma0_n = sm.centroid_px / f;
  // The body covariance of a lights fit at `pose` with `unknowns` free parameters; `bias_var`
  // adds a centroid bias (normalised units²), `tilt_info` the information of a tilt prior on
  // ξ's w_x, w_y (the tilt about T's axes). False when singular.
  auto lights_cov = [&](const CameraPoseCT& pose, int unknowns, double bias_var, double tilt_info,
                        Mat6* out) {
    const LightInformation li = light_information(pts, pose);
    const double var = pooled_variance(li.rss, li.rows - unknowns, sm.pnp_centroid_px / f,
                                       sm.pnp_centroid_prior_dof) +
                       bias_var;
    Mat6 info = li.jtj, cov{};
    for (auto& row : info) {
      for (double& v : row) {
        v /= var;
      }
    }
    info[0][0] += tilt_info;
    info[1][1] += tilt_info;
    if (!invert6(info, &cov)) {
      *out = Mat6{};
      return false;
    }
    *out = body_covariance(cov, pose, s.camera_from_body);
    for (auto& row : *out) {
      for (double& v : row) {
        v *= sm.pnp_scale * sm.pnp_scale;
      }
    }
    return true;
  };
  (void)lights_cov(pnp_camera, 6, 0.0, 0.0, &d.cov_pnp);
  // … with the hotspots' bias, for weighing the lights against the IMU's tilt.
  const double hotspot_n = sm.pnp_hotspot_m / norm3(pnp_camera.camera_in_target());
  Mat6 cov_lights_biased{};
  (void)lights_cov(pnp_camera, 6, hotspot_n * hotspot_n, 0.0, &cov_lights_biased);
  CameraPoseCT cam = pnp_camera;
  Mat3 R_prior = pnp_camera.R_TC();  // the coarse wraps' tilt prior (tilt_prior)
  bool imu_prior = false;
  double var_imu = 0.0;
  if (set.mode == MoireMode::kMoire) {
    // ---- sample and dft (timed together when the ambiguity needed them early) ----
    if (!windows_measured) {
      for (int w = 0; w < kWindowCount; ++w) {
        const auto k = static_cast<std::size_t>(w);
        build_window_plan(s.camera, pnp_camera, *s.windows[k], s.optics[k], set.plan, &d.plans[k]);
        sample_window_fixed(image, d.plans[k], set.channel, s.lut, &d.sums[k]);
      }
      stage_done(kStageSample);
      for (int w = 0; w < kWindowCount; ++w) {
        const auto k = static_cast<std::size_t>(w);
        measure_window_phase(d.plans[k], d.sums[k], set.phase, &d.phases[k]);
      }
    }
    for (int w = 0; w < kWindowCount; ++w) {
      const auto k = static_cast<std::size_t>(w);
      select_model_points(d.plans[k], d.phases[k], &d.model[k]);
      const WindowPhase& p = d.phases[k];
      if (!p.valid || p.occluded || p.saturated) {
        m.flags |= kFlagDegradedWindow;
      }
      if (p.partial) {
        m.flags |= kFlagPartialTarget;
      }
      if (p.saturated) {
        m.flags |= kMoireFlagSaturated;
      }
      if (p.occluded) {
        m.flags |= kMoireFlagOccluded;
      }
    }
    stage_done(kStageDft);

    // ---- unwrap and attitude ----
    const Mat3 R0 = pnp_camera.R_TC();
    auto axis_of = [&](int w, double eps) {
      const auto k = static_cast<std::size_t>(w);
      AxisMeasurement a;
      a.valid = d.phases[k].valid && d.model[k].count > 0;
      a.points = &d.model[k];
      a.optics = s.optics[k];
      a.epsilon_rad = eps;
      return a;
    };
    // Coarse first: its half fringe (about 7° of tilt) must cover the tilt prior's error — the
    // lights' alone can exceed it at 1 m (2 mm hotspots: 8°), so a fresh IMU tilt joins them.
    std::array<AxisMeasurement, 2> coarse{axis_of(kCx, d.phases[kCx].phase_rad),
                                          axis_of(kCy, d.phases[kCy].phase_rad)};
    imu_prior = s.tilt_prior(pnp_camera, cov_lights_biased, t_capture_ns, &R_prior, &var_imu);
    if (imu_prior) {
      m.flags |= kMoireFlagTiltFromImu;
    }
    for (auto& c : coarse) {
      double predicted = 0.0;
      if (c.valid && imu_prior) {
        predicted = predicted_offset(*c.points, c.optics, R_prior);
        c.epsilon_rad += kTwoPi * nearest_wrap(predicted, c.epsilon_rad);
      }
      if (c.valid && det_abs(c.epsilon_rad - predicted) > 0.75 * kDetPi) {
        m.flags |= kMoireFlagCoarseWrapUncertain;
      }
    }
    std::array<double, 2> pp{};
    const Mat3 Rc = solve_tilt(coarse, R_prior, &pp);
    // Fine wraps from the coarse attitude (the paper's rule), checked against last frame.
    std::array<AxisMeasurement, 2> fine{axis_of(kFx, 0.0), axis_of(kFy, 0.0)};
    for (int a = 0; a < 2; ++a) {
      const auto ka = static_cast<std::size_t>(a);
      const int w = a == 0 ? kFx : kFy;
      AxisMeasurement& fm = fine[ka];
      if (!fm.valid) {
        continue;
      }
      const double meas = d.phases[static_cast<std::size_t>(w)].phase_rad;
      // The resolution pass of the cross-check takes the wrap from the lights' attitude instead
      // (a coarse phase near ±π can wrap where the lights cannot be 7° off).
      const Mat3& Rw = coarse[ka].valid && !fine_wrap_from_lights ? Rc : R_prior;
      int wrap = nearest_wrap(predicted_offset(*fm.points, fm.optics, Rw), meas);
      fm.epsilon_rad = meas + kTwoPi * wrap;
      const double last = s.last_principal_phase[ka];
      if (prior.fine_wrap && last == last) {
        const double now = principal_point_phase(fm, Rw);
        const int jump = nearest_wrap(last, now);
        if (jump != 0) {
          m.flags |= kFlagWrapDisagreement;
          if (!coarse[ka].valid) {
            wrap += jump;  // no coarse window: continuity decides, inside its validity
            fm.epsilon_rad = meas + kTwoPi * wrap;
            d.used_history = true;
          }
        }
      }
      d.fine_wrap[ka] = wrap;
    }
    std::array<AxisMeasurement, 2> use{};
    for (int a = 0; a < 2; ++a) {
      const auto ka = static_cast<std::size_t>(a);
      if (fine[ka].valid) {
        use[ka] = fine[ka];
        d.source[ka] = AttitudeSource::kFine;
      } else if (coarse[ka].valid) {
        use[ka] = coarse[ka];
        d.source[ka] = AttitudeSource::kCoarse;
        m.flags |= kMoireFlagCoarseAttitude;
      } else {
        use[ka].valid = false;
        d.source[ka] = AttitudeSource::kLights;
        m.flags |= kMoireFlagLightsAttitude;
      }
    }
    m.extra[kColAttXSource] = static_cast<double>(d.source[0]);
    m.extra[kColAttYSource] = static_cast<double>(d.source[1]);
    if (use[0].valid || use[1].valid) {
      Mat3 R = R0;
      Vec3 c = pnp_camera.camera_in_target();
      for (int outer = 0; outer < 2; ++outer) {
        R = solve_tilt(use, R, &pp);
        CameraPoseCT start;
        start.R_CT = transpose3(R);
        start.t_CT = -mulv(start.R_CT, c);
        PnpResult r = (use[0].valid && use[1].valid) ? refine_with_fixed_axis(pts, start)
                                                     : refine_pnp(pts, start);
        if (!r.ok) {
          break;
        }
        R = r.pose.R_TC();
        c = r.pose.camera_in_target();
      }
      R = solve_tilt(use, R, &pp);
      cam.R_CT = transpose3(R);
      cam.t_CT = -mulv(cam.R_CT, c);
      d.principal_phase = pp;
      m.extra[kColPhasePx] = pp[0];
      m.extra[kColPhasePy] = pp[1];
    }
    // Paper eq. 10 positions (exact refraction, h from eq. 1), with the paper's unwrapping.
    const Vec3 c_pnp = pnp_camera.camera_in_target();
    for (int a = 0; a < 2; ++a) {
      const int fw = a == 0 ? kFx : kFy, cw = a == 0 ? kCx : kCy;
      PaperAxisInput in;
      auto start_of = [&](int w, bool* valid, double* phase, double* other) {
        const auto k = static_cast<std::size_t>(w);
        *valid = d.phases[k].valid;
        *phase = det_wrap_pi(d.plans[k].start_theta_rad + d.phases[k].phase_rad);
        const Vec3 ray = mulv(R0, d.plans[k].start_ray_C);
        *other = (a == 0 ? ray.y() : ray.x()) / ray.z();
      };
      start_of(fw, &in.fine_valid, &in.fine_phase_rad, &in.fine_other_slope);
      start_of(cw, &in.coarse_valid, &in.coarse_phase_rad, &in.coarse_other_slope);
      in.altitude_m = d.altitude_eq1_m;
      in.seed_position_m = a == 0 ? c_pnp.x() : c_pnp.y();
      in.t_ns = t_capture_ns;
      PaperUnwrapper& unwrapper = a == 0 ? s.paper_x : s.paper_y;
      if (!prior.eq10) {
        unwrapper.reset();  // its prediction is past the half fringe it needs
      }
      const PaperAxisResult r = unwrapper.update(in);
      d.paper_valid[static_cast<std::size_t>(a)] = r.valid && !r.from_coarse;
      d.paper_fine_phase[static_cast<std::size_t>(a)] = in.fine_phase_rad;
      d.paper_fine_wrap[static_cast<std::size_t>(a)] = r.fine_wrap;
      if (r.disagreement) {
        m.flags |= kFlagWrapDisagreement;
      }
      if (r.valid) {
        m.extra[a == 0 ? kColXEq10 : kColYEq10] = r.position_m;
      }
    }
  }

  // ---- output ----
  d.camera = cam;
  d.ok = true;
  const Vec3 c = cam.camera_in_target();
  if (set.mode == MoireMode::kMoire) {
    // Phase and wrap count at each window's start under the final pose (the paper's φ and n).
    for (int w = 0; w < kWindowCount; ++w) {
      const auto k = static_cast<std::size_t>(w);
      const MoireWindow& win = *s.windows[k];
      const double across = 0.5 * (win.axis == MoireAxis::kX ? win.min_m.y() + win.max_m.y()
                                                             : win.min_m.x() + win.max_m.x());
      const Vec3 q0 = win.axis == MoireAxis::kX ? Vec3(win.start_m, across, 0.0)
                                                : Vec3(across, win.start_m, 0.0);
      const double phi = s.optics[k].phase(q0 - c);
      const double wrapped = det_wrap_pi(phi);
      m.extra[static_cast<std::size_t>(kColPhaseFx + 2 * w)] = wrapped;
      m.extra[static_cast<std::size_t>(kColWrapFx + 2 * w)] =
          static_cast<double>(nearest_wrap(phi, wrapped));
    }
  }
  const Pose T_C{cam.R_TC(), c};
  m.target_from_body = compose(T_C, s.camera_from_body);
  m.status = VisionStatus::kOk;
  m.flags |= kFlagAttitudeFromVision;
  // ---- 1σ and the cross-check ----
  int fringe_axes = 0;
  for (const AttitudeSource src : d.source) {
    fringe_axes += set.mode == MoireMode::kMoire && src != AttitudeSource::kLights ? 1 : 0;
  }
  if (d.branch_from_fringes && (fringe_axes < 2 || (m.flags & kFlagDegradedWindow) != 0)) {
    // The fringes chose the branch of an ambiguous 4-light view: only all of them, clean, may.
    return lose();
  }
  if (fringe_axes == 0) {
    d.cov_moire = d.cov_pnp;
  } else {
    // The moiré pose: the lights' residual with the tilt held (6 − fringe axes unknowns), plus
    // one fringe row per axis the fringes measured.
    const LightInformation li = light_information(pts, cam);
    const double var =
        pooled_variance(li.rss, li.rows - (6 - fringe_axes), sigma0_n, sm.centroid_prior_dof);
    Mat6 info = li.jtj, cov{};
    for (auto& row : info) {
      for (double& v : row) {
        v /= var;
      }
    }
    for (int a = 0; a < 2; ++a) {
      const AttitudeSource src = d.source[static_cast<std::size_t>(a)];
      if (src == AttitudeSource::kLights) {
        continue;
      }
      const auto w = static_cast<std::size_t>(src == AttitudeSource::kFine ? (a == 0 ? kFx : kFy)
                                                                           : (a == 0 ? kCx : kCy));
      // The larger of the white-noise σ and the measured block spread, plus the floor.
      const double white = sm.phase_correlation * d.phases[w].sigma_rad;
      const double spread = d.phases[w].block_sigma_rad;
      const double meas = white > spread ? white : spread;
      const double floor =
          src == AttitudeSource::kFine ? sm.phase_floor_rad : sm.coarse_phase_floor_rad;
      const double sig = det_sqrt(meas * meas + floor * floor);
      add_fringe_information(s.optics[w], d.model[w], cam, sig, &info);
    }
    d.cov_moire = body_covariance(invert6(info, &cov) ? cov : Mat6{}, cam, s.camera_from_body);
  }
  for (std::size_t i = 0; i < 6; ++i) {
    for (std::size_t j = 0; j < 6; ++j) {
      d.cov_moire[i][j] *= sm.scale[i] * sm.scale[j];
    }
  }
  m.covariance.setZero();
  const Mat6& out_cov = set.mode == MoireMode::kMoire ? d.cov_moire : d.cov_pnp;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      m.covariance(i, j) = out_cov[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    }
  }
  if (fringe_axes > 0) {
    // The moiré pose against what the frame says without the fringes: the lights, and the
    // IMU's tilt beside them when it took part in the wraps (the lights alone would hold the
    // hotspots' tilt bias against the fringes).
    Pose ref_body =
        compose(Pose{pnp_camera.R_TC(), pnp_camera.camera_in_target()}, s.camera_from_body);
    Mat6 ref_cov = d.cov_pnp;
    if (imu_prior) {
      CameraPoseCT start;
      start.R_CT = transpose3(R_prior);
      start.t_CT = -mulv(start.R_CT, pnp_camera.camera_in_target());
      const PnpResult r = refine_with_fixed_axis(pts, start);
      Mat6 cov{};
      if (r.ok && lights_cov(r.pose, 4, hotspot_n * hotspot_n, 1.0 / var_imu, &cov)) {
        ref_cov = cov;
        ref_body = compose(Pose{r.pose.R_TC(), r.pose.camera_in_target()}, s.camera_from_body);
      }
    }
    d.check =
        cross_check(m.target_from_body, d.cov_moire, ref_body, ref_cov, set.cross_check_sigmas);
    if (imu_prior) {
      // … and against the lights alone (their σ with the hotspots' bias): an IMU tilt that
      // passed the gate but is not the board's must not carry the wraps where the lights say no.
      const CrossCheck alone = cross_check(
          m.target_from_body, d.cov_moire,
          compose(Pose{pnp_camera.R_TC(), pnp_camera.camera_in_target()}, s.camera_from_body),
          cov_lights_biased, set.cross_check_sigmas);
      if (alone.worst_ratio > d.check.worst_ratio) {
        d.check.worst_ratio = alone.worst_ratio;
        d.check.worst_axis = alone.worst_axis;
      }
      d.check.agree = d.check.agree && alone.agree;
    }
    m.extra[kColCrossCheck] = d.check.worst_ratio;
  }
  d.camera = cam;
  stage_done(kStageAttitude);
  return m;
}

}  // namespace deckhand::moire
