// The closed loop: the daemon's flight core flying the simulated vehicle over MT-1 by the
// rendered camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "estimation/nis.h"
#include "sim/scenario_file.h"
#include "sim/sim_loop.h"
#include "sim/sim_metrics.h"

namespace deckhand::sim {
namespace {

const std::string kSrc = DECKHAND_SOURCE_DIR;

SimSettings hover_moire(double duration_s) {
  SimSettings s;
  s.camera = load_camera_file(kSrc + "/config/cameras/cam-moire.toml");
  s.target = load_target_file(kSrc + "/config/targets/mt1.toml");
  s.vehicle = VehicleParams::draganflyer();
  s.daemon.realtime.bench_mode = true;
  s.daemon.flight.hover_height_m = 0.5;
  s.daemon.flight.land_height_m = 0.35;
  s.daemon.control.hover_collective = s.vehicle.hover_collective();
  s.trainer.pilot_sticks = StickCommand::neutral(s.vehicle.hover_collective());
  // Released 10 cm off-centre at 0.5 m, level, rotors holding its weight (the paper's Fig. 15).
  // Sideways: 10 cm forward would put lights D and E out of cam-moire's view at 0.5 m.
  s.initial.p_TB = Vec3(0.0, 0.10, -0.5);
  s.initial.rotor_n.fill(0.25 * s.vehicle.mass_kg * 9.80665);
  s.duration_s = duration_s;
  s.seed = 7;
  return s;
}

TEST(SimLoop, HoverOverMoireTargetCentresTheVehicle) {
  const SimResult r = run_sim(hover_moire(8.0));
  ASSERT_FALSE(r.records.empty());
  EXPECT_GT(r.counters.poses, r.counters.frames * 95 / 100) << "vision lost the target";
  const SimRecord& last = r.records.back();
  EXPECT_EQ(last.mode, flight::FlightMode::kHover) << flight::to_string(last.mode);
  EXPECT_TRUE(last.trainer_active);
  const double rms = lateral_rms_m(r, 5.0, 8.0);
  RecordProperty("lateral_rms_m", std::to_string(rms));
  EXPECT_LT(rms, 0.01) << "started 10 cm off";  // issue 9: < 1 cm
  EXPECT_NEAR(last.p_true.z(), -0.5, 0.05);
}

// The EKF weighs the moiré by the moiré's own σ (issue 18; ekf_config.h's per-estimator floors):
// floored at the H's 2 mm / 0.2° instead, the hover's mean position NIS read 0.3 (the filter
// told its best sensor was 10× worse than it is) and its estimate erred by 1.5 mm RMS.
TEST(SimLoop, TheEkfWeighsTheMoireByItsOwnSigma) {
  const SimResult r = run_sim(hover_moire(12.0));
  const SimMetrics m = compute_metrics(r, 5.0, 0.5);
  const est::NisChannel& p = m.nis.vision_position;
  ASSERT_GT(p.count, 150u);
  RecordProperty("nis_position", std::to_string(p.mean()));
  RecordProperty("estimate_rms_m", std::to_string(m.estimate_rms_m));
  EXPECT_GT(p.mean(), 1.0) << "the moiré's σ is floored far above itself";
  EXPECT_LT(p.mean(), est::nis_band(p).hi) << "the moiré is trusted beyond its σ";
  EXPECT_GT(m.nis.vision_tilt.mean(), 0.7);
  EXPECT_LT(m.estimate_rms_m, 0.001);
  // The same flight with the moiré floored like the H: the filter under-weighs it.
  SimSettings h_floors = hover_moire(12.0);
  h_floors.daemon.ekf.moire_position_sigma_min_m = h_floors.daemon.ekf.vision_position_sigma_min_m;
  h_floors.daemon.ekf.moire_attitude_sigma_min_rad =
      h_floors.daemon.ekf.vision_attitude_sigma_min_rad;
  const SimMetrics f = compute_metrics(run_sim(h_floors), 5.0, 0.5);
  EXPECT_LT(f.nis.vision_position.mean(), 0.6);
  EXPECT_GT(f.estimate_rms_m, 2.0 * m.estimate_rms_m);
}

TEST(SimLoop, RerunIsBitIdentical) {
  const SimResult a = run_sim(hover_moire(2.0));
  const SimResult b = run_sim(hover_moire(2.0));
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    ASSERT_EQ(a.records[i].p_true, b.records[i].p_true) << "step " << i;
    ASSERT_EQ(a.records[i].p_est, b.records[i].p_est) << "step " << i;
  }
}

TEST(ScenarioFile, HoverMoireScenarioReadsAsWritten) {
  const Scenario sc = load_scenario_file(kSrc + "/config/scenarios/hover-moire.toml");
  EXPECT_EQ(sc.name, "hover-moire");
  EXPECT_EQ(sc.settings.vehicle.name, "draganflyer");
  EXPECT_DOUBLE_EQ(sc.settings.duration_s, 60.0);
  EXPECT_DOUBLE_EQ(sc.settings.initial.p_TB.y(), 0.10);
  EXPECT_DOUBLE_EQ(sc.settings.camera_latency_s, 0.05);
  EXPECT_DOUBLE_EQ(sc.settings.daemon.flight.hover_height_m, 0.5);
  EXPECT_TRUE(sc.settings.daemon.realtime.bench_mode);
  EXPECT_DOUBLE_EQ(sc.metrics_from_s, 10.0);
  EXPECT_EQ(sc.settings.daemon.imu.protocol, imu::ImuProtocol::kGx1);  // bytes on the wire
  EXPECT_DOUBLE_EQ(sc.settings.imu_rate_hz, 100.0);
}

TEST(ScenarioFile, UnknownKeyIsAnErrorNamingFileAndKey) {
  const std::string text =
      "name = \"x\"\ncamera = \"" + kSrc + "/config/cameras/cam-moire.toml\"\ntarget = \"" + kSrc +
      "/config/targets/mt1.toml\"\nduration_s = 1.0\n[camera_model]\nfsp = 30\n";
  TomlDocument doc = TomlDocument::parse(text, "bad.toml");
  TableReader root = doc.root();
  try {
    (void)read_scenario(root, ".");
    FAIL() << "accepted an unknown key";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.toml:6"), std::string::npos) << what;
    EXPECT_NE(what.find("fsp"), std::string::npos) << what;
  }
}

TEST(SimMetrics, CsvHasOneRowPerCycleAndTheMetricsSeeTheHover) {
  const SimResult r = run_sim(hover_moire(3.0));
  const std::string csv = records_csv(r);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')),
            r.records.size() + 1);
  const SimMetrics m = compute_metrics(r, 2.5, 0.5);
  EXPECT_GT(m.first_hover_s, 0.0);
  EXPECT_LT(m.first_hover_s, 2.5);
  EXPECT_EQ(m.first_failsafe_s, -1.0);
  EXPECT_GT(m.lateral_max_m, m.lateral_rms_m);
  EXPECT_NE(format_metrics(m, r).find("lateral_rms"), std::string::npos);
}

// Over an H a half-turn is the same target: a vehicle hovering at 179° to it is aligned (1°
// off), over the moiré board it is 179° off.
TEST(SimMetrics, YawErrorIsTakenModuloTheTargetsSymmetry) {
  SimResult r;
  for (int k = 0; k < 100; ++k) {
    SimRecord q;
    q.t_s = 0.01 * k;
    q.p_level = Vec3(0.0, 0.0, -0.5);
    q.att_true.yaw_rad = deg_to_rad(k % 2 == 0 ? 179.0 : -179.0);
    q.mode = flight::FlightMode::kHover;
    r.records.push_back(q);
  }
  r.yaw_symmetry = 2;
  EXPECT_NEAR(rad_to_deg(compute_metrics(r, 0.0, 0.5).yaw_rms_rad), 1.0, 1e-9);
  r.yaw_symmetry = 1;
  EXPECT_NEAR(rad_to_deg(compute_metrics(r, 0.0, 0.5).yaw_rms_rad), 179.0, 1e-9);
}

}  // namespace
}  // namespace deckhand::sim
