// Developer tool (not a test) for issue 20's nested targets: accuracy per altitude band of the
// nested estimator, or of one marker's estimator alone, on renders.
//
//   nested_devtool moire|h sweep nested|outer|inner|reference LO HI BANDS FRAMES [SEED]
//       independent frames (estimator reset before each) in BANDS equal bands over [LO, HI]
//   nested_devtool moire|h descent nested|outer|inner|reference TOP SPEED_M_S [SEED]
//       a continuous descent at 30 fps from TOP to 0.08 m, figures per 5 cm band
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/unit/nested/band_stats.h"

using namespace deckhand;
using namespace deckhand::nested::test;

namespace {

// NESTED_LEAVE / NESTED_RETURN (px) override the family's handover margins, NESTED_INNER_HISTORY
// (0/1) its inner_history; NESTED_TILT (deg) the sweep's roll/pitch range.
std::unique_ptr<Rig> make_rig(Family f, const std::string& mode) {
  replay::EstimatorSettings set;
  if (const char* v = std::getenv("NESTED_LEAVE")) {
    set.nested.leave_margin_px = std::atof(v);
  }
  if (const char* v = std::getenv("NESTED_RETURN")) {
    set.nested.return_margin_px = std::atof(v);
  }
  if (const char* v = std::getenv("NESTED_INNER_HISTORY")) {
    set.nested.inner_history = std::string(v) == "1";
  }
  if (mode == "reference") {
    return std::make_unique<Rig>(f, Mode::kNested, reference_target(f), set);
  }
  const Mode m = mode == "outer"   ? Mode::kOuterOnly
                 : mode == "inner" ? Mode::kInnerOnly
                                   : Mode::kNested;
  return std::make_unique<Rig>(f, m, nested_target(f), set);
}

double marker_of(const Rig& rig, const VisionMeasurement& m) {
  if (!rig.tf.inner || rig.est->name().rfind("nested", 0) != 0) {
    return 0;
  }
  return m.extra[rig.est->extra_column_names().size() - 3];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: see the header of nested_devtool.cpp\n");
    return 2;
  }
  const Family fam = std::string(argv[1]) == "moire" ? Family::kMoire : Family::kH;
  const std::string what = argv[2], mode = argv[3];
  auto rig = make_rig(fam, mode);
  const bool inner_only = mode == "inner";
  const bool mod_pi = fam == Family::kH;
  if (what == "sweep" && argc >= 8) {
    const double lo = std::atof(argv[4]), hi = std::atof(argv[5]);
    const int bands = std::atoi(argv[6]), frames = std::atoi(argv[7]);
    std::mt19937_64 rng(argc > 8 ? std::strtoull(argv[8], nullptr, 10) : 1);
    for (int b = 0; b < bands; ++b) {
      BandStats st;
      st.lo = lo + (hi - lo) * b / bands;
      st.hi = lo + (hi - lo) * (b + 1) / bands;
      std::uniform_real_distribution<double> uh(st.lo, st.hi);
      for (int i = 0; i < frames; ++i) {
        SceneOptions o;
        if (const char* v = std::getenv("NESTED_TILT")) {
          o.tilt_max_deg = std::atof(v);
        }
        const Scene s = landing_scene(rng, uh(rng), o);
        rig->est->reset();
        VisionMeasurement m = rig->run(s.request, static_cast<std::uint64_t>(i), 1000000000LL * i);
        if (inner_only && m.ok()) {
          m.target_from_body = rig->to_target(m.target_from_body);
        }
        st.add(m, s.truth, mod_pi, marker_of(*rig, m));
        if (std::getenv("NESTED_VERBOSE") != nullptr) {  // flags and the estimator's columns
          std::printf("  %d ok %d flags 0x%x |", i, m.ok() ? 1 : 0, m.flags);
          const auto names = rig->est->extra_column_names();
          for (std::size_t c = 0; c < names.size(); ++c) {
            std::printf(" %.*s %g", static_cast<int>(names[c].size()), names[c].data(), m.extra[c]);
          }
          std::printf("\n");
        }
      }
      std::printf("%s\n", st.line().c_str());
      std::fflush(stdout);
    }
    return 0;
  }
  if (what == "descent" && argc >= 6) {
    const double top = std::atof(argv[4]), speed = std::atof(argv[5]);
    std::mt19937_64 rng(argc > 6 ? std::strtoull(argv[6], nullptr, 10) : 1);
    SceneOptions o;
    o.any_yaw = false;
    o.yaw_deg = std::uniform_real_distribution<double>(-180, 180)(rng);
    const double dt = 1.0 / 30;
    const int n = static_cast<int>((top - 0.08) / (speed * dt)) + 1;
    BandStats st;
    st.hi = top;
    st.lo = top - 0.05;
    for (int i = 0; i < n; ++i) {
      const double h = top - speed * dt * i;
      if (h < st.lo) {
        std::printf("%s\n", st.line().c_str());
        const double hi = st.lo;
        st = BandStats{};
        st.hi = hi;
        st.lo = hi - 0.05;
      }
      Scene s = landing_scene(rng, h, o);
      VisionMeasurement m = rig->run(s.request, static_cast<std::uint64_t>(i),
                                     static_cast<std::int64_t>(i * dt * 1e9));
      if (inner_only && m.ok()) {
        m.target_from_body = rig->to_target(m.target_from_body);
      }
      st.add(m, s.truth, mod_pi, marker_of(*rig, m));
      if (std::getenv("NESTED_VERBOSE") != nullptr) {
        BandStats one;
        one.add(m, s.truth, mod_pi, 0);
        std::printf("  %d h %.3f ok %d marker %g err x %.2f y %.2f mm roll %.3f |", i, h,
                    m.ok() ? 1 : 0, marker_of(*rig, m), 1e3 * one.rms(0), 1e3 * one.rms(1),
                    one.rms(3));
        const auto names = rig->est->extra_column_names();
        for (std::size_t k = 0; k < names.size(); ++k) {
          if (!std::isnan(m.extra[k])) {
            std::printf(" %.*s=%g", static_cast<int>(names[k].size()), names[k].data(), m.extra[k]);
          }
        }
        std::int64_t ns = 0;
        for (auto v : m.stage_ns) {
          ns += v;
        }
        std::printf(" flags=%x t_us=%.0f\n", m.flags, 1e-3 * static_cast<double>(ns));
      }
    }
    std::printf("%s\n", st.line().c_str());
    return 0;
  }
  if (what == "frames" && argc >= 6) {
    // nested_devtool FAMILY frames MODE H COUNT [SEED]: per frame, the error and the family's
    // extra columns (estimator reset before each frame).
    const double h = std::atof(argv[4]);
    const int count = std::atoi(argv[5]);
    std::mt19937_64 rng(argc > 6 ? std::strtoull(argv[6], nullptr, 10) : 1);
    const auto names = rig->est->extra_column_names();
    for (int i = 0; i < count; ++i) {
      const Scene s = landing_scene(rng, h, SceneOptions{});
      rig->est->reset();
      VisionMeasurement m = rig->run(s.request, static_cast<std::uint64_t>(i), 1000000000LL * i);
      if (inner_only && m.ok()) {
        m.target_from_body = rig->to_target(m.target_from_body);
      }
      BandStats st;
      st.add(m, s.truth, mod_pi, 0);
      std::printf("%d ok %d err x %.2f y %.2f mm roll %.3f pitch %.3f |", i, m.ok() ? 1 : 0,
                  1e3 * st.rms(0), 1e3 * st.rms(1), st.rms(3), st.rms(4));
      for (std::size_t k = 0; k < names.size(); ++k) {
        if (!std::isnan(m.extra[k])) {
          std::printf(" %.*s=%g", static_cast<int>(names[k].size()), names[k].data(), m.extra[k]);
        }
      }
      std::printf("\n");
    }
    return 0;
  }
  std::fprintf(stderr, "usage: see the header of nested_devtool.cpp\n");
  return 2;
}
