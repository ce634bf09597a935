#include "sim/sim_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pipeline/flight_core.h"

namespace deckhand::sim {
namespace {

constexpr double kSettledM = 0.02;

double lateral(const Vec3& p) {
  return std::hypot(p.x(), p.y());
}

}  // namespace

SimMetrics compute_metrics(const SimResult& r, double from_s, double hover_height_m) {
  SimMetrics m;
  m.from_s = from_s;
  m.to_s = from_s - 1.0;
  double lat2 = 0.0, h2 = 0.0, yaw2 = 0.0, est2 = 0.0;
  std::size_t n = 0;
  m.first_event_s = r.first_event_s;
  bool flown = false, trainer_was_active = false;
  std::uint32_t vision_updates = 0;
  for (const SimRecord& rec : r.records) {
    if (rec.nis.vision_position.count != vision_updates) {
      vision_updates = rec.nis.vision_position.count;
      if (r.touchdown_t_s < 0.0 || rec.t_s <= r.touchdown_t_s) {
        m.last_vision_s = rec.t_s;
        m.blind_from_m = -rec.p_level.z();
      }
    }
    const bool lost =
        rec.mode == flight::FlightMode::kTargetLost || rec.mode == flight::FlightMode::kFailsafe;
    if (lost) {
      m.lost_lateral_max_m = std::max(m.lost_lateral_max_m, lateral(rec.p_level));
    }
    if (m.first_lost_s >= 0.0 && m.reacquired_s < 0.0 && rec.mode == flight::FlightMode::kHover) {
      m.reacquired_s = rec.t_s;
    }
    flown = flown || pipeline::FlightCore::flying(rec.mode);
    if (flown && m.first_handback_s < 0.0 && rec.mode == flight::FlightMode::kStandby) {
      m.first_handback_s = rec.t_s;
    }
    trainer_was_active = trainer_was_active || rec.trainer_active;
    if (trainer_was_active && m.trainer_released_s < 0.0 && !rec.trainer_active) {
      m.trainer_released_s = rec.t_s;
    }
    if (m.first_hover_s < 0.0 && rec.mode == flight::FlightMode::kHover) {
      m.first_hover_s = rec.t_s;
    }
    if (m.first_failsafe_s < 0.0 && rec.mode == flight::FlightMode::kFailsafe) {
      m.first_failsafe_s = rec.t_s;
    }
    if (m.first_lost_s < 0.0 && rec.mode == flight::FlightMode::kTargetLost) {
      m.first_lost_s = rec.t_s;
    }
    // Airborne: up to the first touchdown (then the vehicle rests on the deck, disarmed).
    const bool airborne = !rec.on_ground && (r.touchdown_t_s < 0.0 || rec.t_s < r.touchdown_t_s);
    if (!airborne) {
      continue;
    }
    const double e = lateral(rec.p_level);
    if (e >= kSettledM) {
      m.settle_s = -1.0;
    } else if (m.settle_s < 0.0) {
      m.settle_s = rec.t_s;
    }
    if (rec.t_s < from_s) {
      continue;
    }
    ++n;
    m.to_s = rec.t_s;
    lat2 += e * e;
    m.lateral_max_m = std::max(m.lateral_max_m, e);
    const double dz = rec.p_level.z() + hover_height_m;
    h2 += dz * dz;
    // Modulo the target's symmetry: over an H, a vehicle aligned at 180° is aligned.
    const double sym = static_cast<double>(std::max(r.yaw_symmetry, 1));
    const double dy = wrap_pi(rec.att_true.yaw_rad * sym) / sym;
    yaw2 += dy * dy;
    const double de = lateral(rec.p_est - (r.level_frame ? rec.p_level : rec.p_true));
    est2 += de * de;
  }
  m.samples = n;
  if (n > 0) {
    const double k = 1.0 / static_cast<double>(n);
    m.lateral_rms_m = std::sqrt(lat2 * k);
    m.height_rms_m = std::sqrt(h2 * k);
    m.yaw_rms_rad = std::sqrt(yaw2 * k);
    m.estimate_rms_m = std::sqrt(est2 * k);
  }
  if (!r.records.empty()) {
    m.final_mode = r.records.back().mode;
  }
  if (r.touchdown_t_s >= 0.0 && m.last_vision_s >= 0.0) {
    m.blind_s = r.touchdown_t_s - m.last_vision_s;
  } else {
    m.blind_from_m = -1.0;
  }
  // ---- NIS (issue 18): the updates between the window's first record and the last.
  {
    const SimRecord* first = nullptr;
    for (const SimRecord& rec : r.records) {
      if (rec.t_s >= from_s) {
        first = &rec;
        break;
      }
    }
    if (first != nullptr) {
      const est::NisCounters& a = first->nis;
      const est::NisCounters& b = r.records.back().nis;
      m.nis.vision_position = est::nis_between(a.vision_position, b.vision_position);
      m.nis.vision_yaw = est::nis_between(a.vision_yaw, b.vision_yaw);
      m.nis.vision_tilt = est::nis_between(a.vision_tilt, b.vision_tilt);
      m.nis.range = est::nis_between(a.range, b.range);
      m.nis.deck = est::nis_between(a.deck, b.deck);
    }
  }
  // From the start of the event that led to it: the latest one before the failsafe.
  double first_failsafe = -1.0;
  for (double t : {m.first_failsafe_s, m.first_handback_s}) {
    if (t >= 0.0 && (first_failsafe < 0.0 || t < first_failsafe)) {
      first_failsafe = t;
    }
  }
  for (double start : r.event_starts_s) {
    if (first_failsafe >= start) {
      m.time_to_failsafe_s = first_failsafe - start;
    }
  }
  return m;
}

std::string format_metrics(const SimMetrics& m, const SimResult& r, const Goals* goals) {
  const Goals none;
  const Goals& g = goals != nullptr ? *goals : none;
  std::string out;
  char line[200];
  // A figure, its unit and the goal the scenario states for it (in the same unit).
  auto add = [&](const char* name, double v, double scale, const char* unit,
                 const char* goal_key = nullptr) {
    const std::string goal = goal_key != nullptr ? g.describe(goal_key, scale, unit, v) : "";
    std::snprintf(line, sizeof line, "%-22s %.4f %s%s\n", name, v * scale, unit, goal.c_str());
    out += line;
  };
  // A time that may not have happened: "never" instead of a number.
  auto when = [&](const char* name, double t, const char* note = "",
                  const char* goal_key = nullptr) {
    if (t < 0.0) {
      const std::string goal = goal_key != nullptr ? g.describe(goal_key, 1.0, "s") : "";
      std::snprintf(line, sizeof line, "%-22s never%s%s\n", name, note, goal.c_str());
      out += line;
    } else {
      const std::string goal = goal_key != nullptr ? g.describe(goal_key, 1.0, "s", t) : "";
      std::snprintf(line, sizeof line, "%-22s %.4f s%s%s\n", name, t, note, goal.c_str());
      out += line;
    }
  };
  if (m.samples == 0) {
    std::snprintf(line, sizeof line, "window                 %.2f s .. (no airborne cycle)\n",
                  m.from_s);
    out += line;
  } else {
    std::snprintf(line, sizeof line, "window                 %.2f .. %.2f s (airborne)\n", m.from_s,
                  m.to_s);
    out += line;
    add("lateral_rms", m.lateral_rms_m, 100.0, "cm", "lateral_rms_m");
    add("lateral_max", m.lateral_max_m, 100.0, "cm", "lateral_max_m");
    add("height_rms", m.height_rms_m, 100.0, "cm", "height_rms_m");
    add("yaw_rms", rad_to_deg(m.yaw_rms_rad), 1.0, "deg", "yaw_rms_deg");
    add("estimate_rms", m.estimate_rms_m, 100.0, "cm", "estimate_rms_m");
  }
  when("settle", m.settle_s, " (lateral < 2 cm from then on)", "settle_s");
  when("first_hover", m.first_hover_s);
  when("first_target_lost", m.first_lost_s);
  when("first_failsafe", m.first_failsafe_s);
  if (m.first_event_s >= 0.0) {
    when("first_event", m.first_event_s);
    when("time_to_failsafe", m.time_to_failsafe_s, " (from the event before FAILSAFE/hand-back)",
         "time_to_failsafe_s");
    when("reacquired", m.reacquired_s, " (first HOVER after TARGET_LOST)");
    add("lost_lateral_max", m.lost_lateral_max_m, 100.0, "cm (while lost or in failsafe)");
    when("first_handback", m.first_handback_s);
    when("trainer_released", m.trainer_released_s);
  }
  std::snprintf(line, sizeof line, "final_mode             %s\n", flight::to_string(m.final_mode));
  out += line;
  when("touchdown_t", r.touchdown_t_s);
  if (r.touchdown_t_s >= 0.0) {
    add("touchdown_offset", lateral(r.touchdown_p), 100.0, "cm", "touchdown_offset_m");
    add("touchdown_speed", r.touchdown_speed_m_s, 1.0, "m/s relative to the deck",
        "touchdown_speed_m_s");
    add("touchdown_tilt", rad_to_deg(r.touchdown_tilt_rad), 1.0, "deg from the deck's normal",
        "touchdown_tilt_deg");
    add("touchdown_deck_tilt",
        rad_to_deg(std::max(std::abs(r.touchdown_deck_att.roll_rad),
                            std::abs(r.touchdown_deck_att.pitch_rad))),
        1.0, "deg");
    if (m.blind_s >= 0.0) {
      std::snprintf(line, sizeof line,
                    "blind                  %.3f s from %.3f m (the last vision update to "
                    "touchdown)\n",
                    m.blind_s, m.blind_from_m);
      out += line;
    } else {
      out += "blind                  the whole descent (no vision update)\n";
    }
  }
  std::snprintf(line, sizeof line, "frames                 %llu (poses %llu)\n",
                static_cast<unsigned long long>(r.counters.frames),
                static_cast<unsigned long long>(r.counters.poses));
  out += line;
  // ---- NIS (issue 18): mean over the window's accepted updates, beside the 95 % band of a mean
  // of that many χ²(dof) values.
  const std::pair<const char*, const est::NisChannel*> channels[] = {
      {"nis_vision_position", &m.nis.vision_position},
      {"nis_vision_yaw", &m.nis.vision_yaw},
      {"nis_vision_tilt", &m.nis.vision_tilt},
      {"nis_deck", &m.nis.deck},
      {"nis_range", &m.nis.range}};
  for (const auto& [name, c] : channels) {
    if (c->count + c->gated == 0) {
      continue;
    }
    const est::NisBand band = est::nis_band(*c);
    std::snprintf(line, sizeof line,
                  "%-22s %.4f (%u dof, %u updates, %u gated; 95 %% band %.4f .. %.4f: %s)\n", name,
                  c->mean(), c->dof, c->count, c->gated, band.lo, band.hi,
                  band.inside(c->mean()) ? "inside" : (c->mean() < band.lo ? "below" : "above"));
    out += line;
  }
  return out;
}

std::string records_csv(const SimResult& r) {
  std::string out =
      "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,vx_m_s,vy_m_s,vz_m_s,x_est_m,y_est_m,z_est_m,"
      "roll_est_rad,pitch_est_rad,yaw_est_rad,nav_status,mode,command_valid,trainer_active,"
      "collective,roll_stick,pitch_stick,yaw_stick,deck_heave_m,deck_roll_rad,deck_pitch_rad,"
      "x_level_m,y_level_m,z_level_m,on_ground,nis_vision_position,nis_vision_yaw,"
      "nis_vision_tilt,nis_deck,nis_range\n";
  char line[512];
  const SimRecord* prev = nullptr;
  for (const SimRecord& q : r.records) {
    std::snprintf(line, sizeof line,
                  "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
                  "%u,%s,%d,%d,%.5f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d\n",
                  q.t_s, q.p_true.x(), q.p_true.y(), q.p_true.z(), q.att_true.roll_rad,
                  q.att_true.pitch_rad, q.att_true.yaw_rad, q.v_true.x(), q.v_true.y(),
                  q.v_true.z(), q.p_est.x(), q.p_est.y(), q.p_est.z(), q.att_est.roll_rad,
                  q.att_est.pitch_rad, q.att_est.yaw_rad, static_cast<unsigned>(q.nav_status),
                  flight::to_string(q.mode), q.command_valid ? 1 : 0, q.trainer_active ? 1 : 0,
                  q.sticks.collective, q.sticks.roll, q.sticks.pitch, q.sticks.yaw, q.deck_heave_m,
                  q.deck_att.roll_rad, q.deck_att.pitch_rad, q.p_level.x(), q.p_level.y(),
                  q.p_level.z(), q.on_ground ? 1 : 0);
    out += line;
    out.pop_back();  // the NIS columns: the update fused since the previous row, else empty
    const est::NisChannel* now[] = {&q.nis.vision_position, &q.nis.vision_yaw, &q.nis.vision_tilt,
                                    &q.nis.deck, &q.nis.range};
    const est::NisChannel* before[] = {
        prev ? &prev->nis.vision_position : nullptr, prev ? &prev->nis.vision_yaw : nullptr,
        prev ? &prev->nis.vision_tilt : nullptr, prev ? &prev->nis.deck : nullptr,
        prev ? &prev->nis.range : nullptr};
    for (int i = 0; i < 5; ++i) {
      out += ',';
      const std::uint32_t seen = before[i] ? before[i]->last_seq : 0;
      if (now[i]->last_seq != seen && std::isfinite(now[i]->last)) {
        std::snprintf(line, sizeof line, "%.6g", now[i]->last);
        out += line;
      }
    }
    out += '\n';
    prev = &q;
  }
  return out;
}

}  // namespace deckhand::sim
