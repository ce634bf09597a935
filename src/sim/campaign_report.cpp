#include "sim/campaign_report.h"

#include <cmath>
#include <cstdio>

#include "sim/number_text.h"

namespace deckhand::sim {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_percentiles(const Percentiles& p) {
  return "{\"p50\": " + shortest(p.p50) + ", \"p95\": " + shortest(p.p95) +
         ", \"max\": " + shortest(p.max) + "}";
}

// The campaign figure a [goals] key is judged on (NaN when it cannot be; sim_speed_x is the
// timing section's).
double campaign_value(const std::string& key, const CampaignSummary& s) {
  const double runs = s.runs > 0 ? static_cast<double>(s.runs) : 1.0;
  if (key == "landed_fraction")
    return s.landed / runs;
  if (key == "crashes")
    return s.crashes;
  if (key == "failsafes")
    return s.failsafes;
  if (key == "touchdown_offset_p95_m")
    return s.touchdown_offset_m.p95;
  if (key == "touchdown_speed_p95_m_s")
    return s.touchdown_speed_m_s.p95;
  if (key == "touchdown_tilt_p95_deg")
    return s.touchdown_tilt_deg.p95;
  if (key == "time_to_land_p95_s")
    return s.time_to_land_s.p95;
  if (key == "sim_speed_x")
    return s.sim_speed_x;
  return std::nan("");
}

bool campaign_goal(const std::string& key) {
  return key == "landed_fraction" || key == "crashes" || key == "failsafes" ||
         key == "touchdown_offset_p95_m" || key == "touchdown_speed_p95_m_s" ||
         key == "touchdown_tilt_p95_deg" || key == "time_to_land_p95_s" || key == "sim_speed_x";
}

std::string json_goal(const Goal& g, double value) {
  // A goal on something that never happened (no touchdown at all) is missed.
  const bool met = std::isfinite(value) && g.met(value);
  return json_string(g.key) + ": {\"goal\": " + shortest(g.bound) +
         ", \"bound\": " + (g.at_least ? "\"min\"" : "\"max\"") +
         ", \"value\": " + shortest(value) + ", \"met\": " + (met ? "true" : "false") + "}";
}

std::string json_ints(const std::vector<int>& v) {
  std::string o = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    o += (i > 0 ? ", " : "") + std::to_string(v[i]);
  }
  return o + "]";
}

// Run indices for the text summary: the first 20, then an ellipsis.
std::string id_list(const std::vector<int>& v) {
  std::string ids;
  for (std::size_t i = 0; i < v.size() && i < 20; ++i) {
    ids += (i > 0 ? " " : "") + std::to_string(v[i]);
  }
  if (v.size() > 20) {
    ids += " …";
  }
  return ids;
}

std::string cell(double v) {
  return std::isfinite(v) ? shortest(v) : std::string();
}

}  // namespace

std::string campaign_json(const CampaignInfo& info, const CampaignSummary& s) {
  std::string o = "{\n";
  o += "  \"scenario\": " + json_string(info.scenario) + ",\n";
  o += "  \"target\": " + json_string(info.target) + ",\n";
  o += "  \"seed\": " + std::to_string(info.seed) + ",\n";
  o += "  \"runs\": " + std::to_string(s.runs) + ",\n";
  o += "  \"landed\": " + std::to_string(s.landed) + ",\n";
  o += "  \"failsafes\": " + std::to_string(s.failsafes) + ",\n";
  o += "  \"crashes\": " + std::to_string(s.crashes) + ",\n";
  o += "  \"touched_down\": " + std::to_string(s.touched_down) + ",\n";
  o += "  \"touchdown_offset_m\": " + json_percentiles(s.touchdown_offset_m) + ",\n";
  o += "  \"touchdown_speed_m_s\": " + json_percentiles(s.touchdown_speed_m_s) + ",\n";
  o += "  \"touchdown_tilt_deg\": " + json_percentiles(s.touchdown_tilt_deg) + ",\n";
  o += "  \"time_to_land_s\": " + json_percentiles(s.time_to_land_s) + ",\n";
  o += "  \"blind_s\": " + json_percentiles(s.blind_s) + ",\n";
  o += "  \"not_landed\": " + json_ints(s.not_landed) + ",\n";
  o += "  \"never_locked\": " + json_ints(s.never_locked) + ",\n";
  o += "  \"simulated_s\": " + shortest_sig(s.simulated_s, 12) + ",\n";
  o += "  \"goals\": {";
  bool first = true;
  const Goal* speed_goal = nullptr;
  if (info.goals != nullptr) {
    for (const Goal& g : info.goals->all()) {
      if (!campaign_goal(g.key)) {
        continue;
      }
      if (g.key == "sim_speed_x") {
        speed_goal = &g;
        continue;
      }
      o += (first ? "\n    " : ",\n    ") + json_goal(g, campaign_value(g.key, s));
      first = false;
    }
  }
  o += first ? "},\n" : "\n  },\n";
  o += "  \"timing\": {\n";
  o += "    \"jobs\": " + std::to_string(s.jobs) + ",\n";
  o += "    \"wall_s\": " + shortest_sig(s.wall_s, 6) + ",\n";
  o += "    \"cpu_s\": " + shortest_sig(s.cpu_s, 6) + ",\n";
  o += "    \"load_1min\": " + (info.load_1min >= 0.0 ? shortest_sig(info.load_1min, 3) : "null") +
       ",\n";
  if (speed_goal != nullptr) {
    // Beside the figure, under a key of its own (one object must not name a key twice).
    const std::string g = json_goal(*speed_goal, s.sim_speed_x);
    o += "    \"sim_speed_x_goal\"" + g.substr(g.find(':')) + ",\n";
  }
  o += "    \"sim_speed_cpu_x\": " + shortest_sig(s.sim_speed_cpu_x, 4) + ",\n";
  o += "    \"sim_speed_x\": " + shortest_sig(s.sim_speed_x, 4) + "\n";
  o += "  }\n}\n";
  return o;
}

std::string campaign_text(const CampaignInfo& info, const CampaignSummary& s) {
  const Goals none;
  const Goals& goals = info.goals != nullptr ? *info.goals : none;
  std::string o;
  char line[256];
  const double runs = s.runs > 0 ? static_cast<double>(s.runs) : 1.0;
  std::snprintf(line, sizeof line, "scenario               %s (target %s, seed %llu)\n",
                info.scenario.c_str(), info.target.c_str(),
                static_cast<unsigned long long>(info.seed));
  o += line;
  o += "runs                   " + std::to_string(s.runs) + "\n";
  o += "landed                 " + std::to_string(s.landed) + " (" +
       shortest_sig(100.0 * s.landed / runs, 4) + " %)" +
       goals.describe("landed_fraction", 100.0, "%", s.landed / runs) + "\n";
  o += "crashes                " + std::to_string(s.crashes) +
       goals.describe("crashes", 1.0, "", static_cast<double>(s.crashes)) + "\n";
  o += "failsafes              " + std::to_string(s.failsafes) +
       goals.describe("failsafes", 1.0, "", static_cast<double>(s.failsafes)) + "\n";
  auto pct = [&](const char* name, const Percentiles& p, double scale, const char* unit,
                 const char* goal_key) {
    std::string text;
    if (p.n == 0) {
      text = "never (no touchdown)";
    } else {
      text = "p50 " + shortest_sig(p.p50 * scale, 4) + ", p95 " + shortest_sig(p.p95 * scale, 4) +
             ", max " + shortest_sig(p.max * scale, 4) + " " + unit;
      text += goals.describe(goal_key, scale, unit, p.p95);
    }
    std::snprintf(line, sizeof line, "%-22s %s\n", name, text.c_str());
    o += line;
  };
  pct("touchdown_offset", s.touchdown_offset_m, 100.0, "cm", "touchdown_offset_p95_m");
  pct("touchdown_speed", s.touchdown_speed_m_s, 1.0, "m/s", "touchdown_speed_p95_m_s");
  pct("touchdown_tilt", s.touchdown_tilt_deg, 1.0, "deg", "touchdown_tilt_p95_deg");
  pct("time_to_land", s.time_to_land_s, 1.0, "s", "time_to_land_p95_s");
  pct("blind", s.blind_s, 1.0, "s from the last vision update", "blind_p95_s");
  if (!s.not_landed.empty()) {
    o += "not_landed             " + id_list(s.not_landed) + "\n";
    o += "never_locked           " + std::to_string(s.never_locked.size()) + " of them" +
         (s.never_locked.empty()
              ? std::string()
              : " (" + id_list(s.never_locked) +
                    "): the target never locked (out of view or never detected)") +
         "\n";
  }
  o += "simulated              " + shortest_sig(s.simulated_s, 6) + " s on " +
       std::to_string(s.jobs) + " jobs in " + shortest_sig(s.wall_s, 4) + " s\n";
  o += "sim_speed              " + shortest_sig(s.sim_speed_x, 4) +
       " x real time per job (wall clock)" +
       goals.describe("sim_speed_x", 1.0, "x", s.sim_speed_x) + "; " +
       shortest_sig(s.sim_speed_cpu_x, 4) + " x per CPU second\n";
  return o;
}

std::string runs_csv_header() {
  return "run,seed,landed,crashed,failsafe,touched_down,touchdown_x_m,touchdown_y_m,"
         "touchdown_offset_m,touchdown_speed_m_s,touchdown_tilt_deg,deck_tilt_deg,"
         "time_to_land_s,final_mode,frames,poses,simulated_s,lateral_rms_m,height_rms_m,"
         "estimate_rms_m,x0_m,y0_m,z0_m,vx0_m_s,vy0_m_s,vz0_m_s,yaw0_deg,wind_m_s,"
         "wind_direction_deg,gust_sigma_u_m_s,gyro_bias_x_deg_s,gyro_bias_y_deg_s,"
         "gyro_bias_z_deg_s,accel_bias_x_m_s2,accel_bias_y_m_s2,accel_bias_z_m_s2,latency_s,"
         "exposure_s,lighting_gain,deck_heave_m,deck_roll_deg,deck_pitch_deg,mass_kg,"
         "max_thrust_n,locked,blind_s,blind_from_m\n";
}

std::string runs_csv_row(const RunOutcome& o) {
  const DispersionDraw& d = o.draw;
  const bool td = o.touched_down;
  std::string r = std::to_string(o.index) + "," + std::to_string(o.seed) + "," +
                  (o.landed ? "1" : "0") + "," + (o.crashed ? "1" : "0") + "," +
                  (o.failsafe ? "1" : "0") + "," + (td ? "1" : "0") + ",";
  const double nan = std::nan("");
  for (double v : {td ? o.touchdown_xy_m.x() : nan, td ? o.touchdown_xy_m.y() : nan,
                   td ? o.touchdown_offset_m : nan, td ? o.touchdown_speed_m_s : nan,
                   td ? o.touchdown_tilt_deg : nan, td ? o.deck_tilt_deg : nan, o.time_to_land_s}) {
    r += cell(v) + ",";
  }
  r += std::string(flight::to_string(o.final_mode)) + "," + std::to_string(o.frames) + "," +
       std::to_string(o.poses);
  const SimMetrics& m = o.metrics;
  for (double v : {o.simulated_s,
                   m.lateral_rms_m,
                   m.height_rms_m,
                   m.estimate_rms_m,
                   d.position_m.x(),
                   d.position_m.y(),
                   d.position_m.z(),
                   d.velocity_m_s.x(),
                   d.velocity_m_s.y(),
                   d.velocity_m_s.z(),
                   d.yaw_deg,
                   d.wind_speed_m_s,
                   d.wind_direction_deg,
                   d.gust_sigma_u_m_s,
                   d.gyro_bias_deg_s.x(),
                   d.gyro_bias_deg_s.y(),
                   d.gyro_bias_deg_s.z(),
                   d.accel_bias_m_s2.x(),
                   d.accel_bias_m_s2.y(),
                   d.accel_bias_m_s2.z(),
                   d.latency_s,
                   d.exposure_s,
                   d.lighting_gain,
                   d.deck_heave_amplitude_m,
                   d.deck_roll_amplitude_deg,
                   d.deck_pitch_amplitude_deg,
                   d.mass_kg,
                   d.max_thrust_n}) {
    r += "," + cell(v);
  }
  r += std::string(",") + (o.locked ? "1" : "0");
  for (double v : {m.blind_s >= 0.0 ? m.blind_s : nan, m.blind_s >= 0.0 ? m.blind_from_m : nan}) {
    r += "," + cell(v);
  }
  return r + "\n";
}

std::string target_outline_csv(const TargetFile& target) {
  std::string o = "polyline,x_m,y_m\n";
  int id = 0;
  auto point = [&](double x, double y) {
    o += std::to_string(id) + "," + shortest_sig(x, 9) + "," + shortest_sig(y, 9) + "\n";
  };
  auto circle = [&](double cx, double cy, double r) {
    for (int k = 0; k <= 72; ++k) {
      const double a = 2.0 * kPi * k / 72.0;
      point(cx + r * std::cos(a), cy + r * std::sin(a));
    }
    ++id;
  };
  auto rect = [&](double x0, double x1, double y0, double y1) {
    point(x0, y0);
    point(x1, y0);
    point(x1, y1);
    point(x0, y1);
    point(x0, y0);
    ++id;
  };
  if (const auto* m = std::get_if<MoireTarget>(&target.target)) {
    const double h = 0.5 * m->board_size_m;
    rect(-h, h, -h, h);
    for (const MoireWindow& w : m->windows) {
      rect(w.min_m.x(), w.max_m.x(), w.min_m.y(), w.max_m.y());
    }
    for (const MoireLight& l : m->lights) {
      circle(l.position_m.x(), l.position_m.y(), l.radius_m);
    }
  } else if (const auto* hm = std::get_if<HMarkerTarget>(&target.target)) {
    const auto v = hm->vertices();
    for (const Vec2& p : v) {
      point(p.x(), p.y());
    }
    point(v[0].x(), v[0].y());
    ++id;
    if (hm->ring_width_m > 0.0) {
      circle(0.0, 0.0, hm->ring_outer_radius_m);
      circle(0.0, 0.0, hm->ring_outer_radius_m - hm->ring_width_m);
    }
  }
  return o;
}

}  // namespace deckhand::sim
