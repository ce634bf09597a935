// Integrity figures of the H-marker estimator (issue 18): runs it over a frame set with truth —
// a dump of the independent renderer (tests/unit/hmarker/independent/h1_render.py) or renderer
// scenarios — in their order, shuffled, or reset before every frame, and writes one CSV row per
// frame: errors and σ per axis (metres, radians), status, flags and the estimator's extras.
//
//   hmarker_integrity (--dump DUMP | --scenario CONDITION --count N --seed S)
//                     [--order sequential|shuffle] [--shuffle-seed S] [--reset]
//                     [--config SETTINGS.toml] --out CSV
//
// CONDITION: clean, occluded, hard, heavy-occlusion (tests/unit/hmarker/support/scenarios.h).
// A shuffled run keeps the stamps of the sequence (frame k of the run at the k-th stamp): the
// frames jump, the clock does not, as after a seek or in a replay of mixed dumps.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "dump_eval.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"

using namespace deckhand;
using namespace deckhand::hmarker;
using namespace deckhand::hmarker::test;

namespace {

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s (--dump DUMP | --scenario CONDITION --count N --seed S) "
               "[--order sequential|shuffle] [--shuffle-seed S] [--reset] [--config FILE] "
               "--out CSV\n",
               argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dump, scenario, order = "sequential", config, out;
  int count = 0;
  std::uint64_t seed = 1, shuffle_seed = 1;
  bool reset = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--dump") {
      dump = next();
    } else if (a == "--scenario") {
      scenario = next();
    } else if (a == "--count") {
      count = std::atoi(next().c_str());
    } else if (a == "--seed") {
      seed = std::strtoull(next().c_str(), nullptr, 10);
    } else if (a == "--order") {
      order = next();
    } else if (a == "--shuffle-seed") {
      shuffle_seed = std::strtoull(next().c_str(), nullptr, 10);
    } else if (a == "--reset") {
      reset = true;
    } else if (a == "--config") {
      config = next();
    } else if (a == "--out") {
      out = next();
    } else {
      return usage(argv[0]);
    }
  }
  if (out.empty() || (dump.empty() == scenario.empty()) ||
      (order != "sequential" && order != "shuffle")) {
    return usage(argv[0]);
  }
  Scenes scenes(DECKHAND_SOURCE_DIR);
  FrameSet set;
  if (!dump.empty()) {
    set = load_dump(dump, scenes.camera.model.width(), scenes.camera.model.height());
  } else {
    Condition c;
    if (!parse_condition(scenario, c) || count <= 0) {
      std::fprintf(stderr, "--scenario %s / --count %d: unknown condition or not positive\n",
                   scenario.c_str(), count);
      return 2;
    }
    const auto seq = make_sequence(c, count, seed, scenes.target, scenes.camera.model);
    set.width = scenes.camera.model.width();
    set.height = scenes.camera.model.height();
    for (int i = 0; i < count; ++i) {
      set.frames.push_back(scenes.render(seq[static_cast<std::size_t>(i)]));
      set.t_ns.push_back(static_cast<std::int64_t>(i) * 50'000'000);
      set.truth.push_back(seq[static_cast<std::size_t>(i)].request.target_from_body);
    }
  }
  HMarkerSettings settings;
  if (!config.empty()) {
    TomlDocument doc = TomlDocument::load(config);
    TableReader root = doc.root();
    TableReader t = root.table("hmarker");
    settings = read_hmarker_settings(t);
  }
  HMarkerEstimator est(scenes.camera, scenes.target, settings);
  std::vector<std::size_t> idx =
      order == "shuffle" ? shuffled(set.frames.size(), shuffle_seed) : shuffled(0, 0);
  if (idx.empty()) {
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
      idx.push_back(i);
    }
  }
  std::vector<std::int64_t> stamps;
  if (order == "shuffle") {
    std::vector<std::int64_t> sorted = set.t_ns;
    stamps = sorted;
  }
  // Run frame by frame (run_order's loop) to keep each frame's vertex-only PnP beside it.
  std::vector<FrameResult> res;
  std::vector<std::array<double, 12>> vref;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const auto one =
        run_order(est, set, {idx[k]}, {stamps.empty() ? set.t_ns[idx[k]] : stamps[k]}, reset);
    res.push_back(one[0]);
    std::array<double, 12> v{};
    v.fill(std::nan(""));
    const auto& ref = est.last_vertex_reference();
    if (ref.valid) {
      const PoseError e = pose_error(ref.target_from_body, set.truth[idx[k]]);
      for (int a = 0; a < 6; ++a) {
        v[static_cast<std::size_t>(a)] = error_of(e, a);
        v[static_cast<std::size_t>(6 + a)] = std::sqrt(ref.covariance(a, a));
      }
    }
    vref.push_back(v);
  }
  std::ofstream os(out);
  os << "index,t_ns,status,flags,z_true,ex,ey,ez,eroll,epitch,eyaw,sx,sy,sz,sroll,spitch,syaw,"
        "vex,vey,vez,veroll,vepitch,veyaw,vsx,vsy,vsz,vsroll,vspitch,vsyaw";
  for (std::string_view n : est.extra_column_names()) {
    os << "," << n;
  }
  os << "\n";
  for (const FrameResult& r : res) {
    os << r.index << "," << r.m.t_capture_ns << "," << (r.m.ok() ? "ok" : "lost") << ","
       << r.m.flags << "," << set.truth[r.index].p.z();
    char b[64];
    for (int a = 0; a < 6; ++a) {
      std::snprintf(b, sizeof b, ",%.9g", r.m.ok() ? error_of(r.e, a) : 0.0);
      os << b;
    }
    for (int a = 0; a < 6; ++a) {
      std::snprintf(b, sizeof b, ",%.9g", r.m.ok() ? output_sigma(r.m, a) : 0.0);
      os << b;
    }
    for (double x : vref[static_cast<std::size_t>(&r - res.data())]) {
      std::snprintf(b, sizeof b, ",%.9g", x);
      os << b;
    }
    for (std::size_t k = 0; k < est.extra_column_names().size(); ++k) {
      std::snprintf(b, sizeof b, ",%.9g", r.m.extra[k]);
      os << b;
    }
    os << "\n";
  }
  const HMarkerStats& st = est.stats();
  std::printf(
      "%zu frames: %llu found, history dropped %llu, cross-check resolved %llu, failed %llu\n",
      res.size(), static_cast<unsigned long long>(st.found),
      static_cast<unsigned long long>(st.history_dropped),
      static_cast<unsigned long long>(st.cross_check_resolved),
      static_cast<unsigned long long>(st.cross_check_failed));
  return 0;
}
