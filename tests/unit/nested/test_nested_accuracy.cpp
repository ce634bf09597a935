// Nested targets on renders, the accuracy figures of issue 20 item 1 (label slow): each nested
// variant swept from its outer marker's envelope down to the deck (0.08 m), per band: found
// share, RMS error of x/y/z and roll/pitch/yaw, and the share of errors within the reported
// 2σ; the outer marker reading the nested target as well as the reference target; the
// handover band crossed down and up without a jump beyond the noise; and frames in shuffled
// order read as each frame alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "tests/unit/nested/band_stats.h"
#include "vision/nested/nested_frames.h"

namespace deckhand::nested::test {
namespace {

double marker_of(const Rig& rig, const VisionMeasurement& m) {
  return m.extra[rig.est->extra_column_names().size() - 3];
}

struct Band {
  double lo, hi;
  double lateral_mm, z_mm, tilt_deg, yaw_deg;  // RMS bounds
  double min_cover;                            // share within 2σ, every axis but `skip_z`
  bool skip_z_cover = false;
  int expect_inner = -1;  // 1: all from the inner, 0: all from the outer, -1: either
};

void sweep(Family f, const std::vector<Band>& bands, int frames, std::uint64_t seed) {
  Rig rig(f, Mode::kNested, nested_target(f));
  std::mt19937_64 rng(seed);
  for (const Band& b : bands) {
    BandStats st;
    st.lo = b.lo;
    st.hi = b.hi;
    std::uniform_real_distribution<double> uh(b.lo, b.hi);
    for (int i = 0; i < frames; ++i) {
      const Scene s = landing_scene(rng, uh(rng), SceneOptions{});
      rig.est->reset();
      const VisionMeasurement m = rig.run(s.request, static_cast<std::uint64_t>(i), 0);
      st.add(m, s.truth, f == Family::kH, marker_of(rig, m));
    }
    std::printf("%s %s\n", f == Family::kMoire ? "MT-1N" : "H-1N", st.line().c_str());
    const std::string where = std::to_string(b.lo) + "-" + std::to_string(b.hi) + " m";
    EXPECT_GE(st.found, frames - 1) << where;
    EXPECT_LT(std::hypot(st.rms(0), st.rms(1)) / std::sqrt(2.0), 1e-3 * b.lateral_mm) << where;
    EXPECT_LT(st.rms(2), 1e-3 * b.z_mm) << where;
    EXPECT_LT(std::max(st.rms(3), st.rms(4)), b.tilt_deg) << where;
    EXPECT_LT(st.rms(5), b.yaw_deg) << where;
    for (int a = 0; a < 6; ++a) {
      if (a == 2 && b.skip_z_cover) {
        continue;
      }
      EXPECT_GE(st.coverage(a), b.min_cover) << where << " axis " << a;
    }
    if (b.expect_inner == 1) {
      EXPECT_EQ(st.inner, st.found) << where;
    } else if (b.expect_inner == 0) {
      EXPECT_EQ(st.inner, 0) << where;
    }
  }
}

// MT-1N from MT-1's envelope (0.3–0.9 m) to the deck: sub-millimetre all the way (the inner
// cell reads as well as MT-1, and better than MT-1 near its floor).
TEST(NestedAccuracy, Mt1nFromMt1sEnvelopeToTheDeck) {
  sweep(Family::kMoire,
        {{0.08, 0.15, 0.2, 0.3, 0.04, 0.05, 0.8, false, 1},
         {0.15, 0.25, 0.3, 0.4, 0.05, 0.08, 0.8, false, 1},
         {0.25, 0.35, 0.4, 1.0, 0.06, 0.15, 0.8, false, 1},
         {0.35, 0.50, 0.8, 2.0, 0.06, 0.3, 0.8, false, -1},
         // MT-1's own bands: its σ is calibrated to a median |e|/σ of 0.4–1.0 (issue 18), so
         // 2σ holds ~85–95 % of 8 frames, not all (as the H's outer bands).
         {0.50, 0.70, 1.0, 3.0, 0.06, 0.3, 0.6, false, 0},
         {0.70, 0.90, 1.0, 3.0, 0.06, 0.3, 0.6, false, 0}},
        8, 21);
}

// H-1N from H-1's envelope (from 1.0 m) to the deck: H-1 reads to ~0.45 m with vertices out
// of view; the inner H's tilt is what a 24 mm marker gives — poor where it is small (0.3–0.5 m,
// a few mm laterally), a millimetre below 0.3 m. The H estimator's z σ is optimistic (issue
// 18, hmtrack): its coverage is printed, not asserted, in the outer's bands.
TEST(NestedAccuracy, H1nFromH1sEnvelopeToTheDeck) {
  sweep(Family::kH,
        {{0.08, 0.18, 2.0, 0.3, 1.0, 0.05, 0.5, false, 1},
         {0.18, 0.28, 3.0, 0.3, 1.0, 0.05, 0.5, false, 1},
         {0.28, 0.38, 12.0, 1.0, 2.5, 0.15, 0.5, false, 1},
         {0.38, 0.48, 12.0, 1.0, 2.5, 0.15, 0.5, false, -1},
         {0.50, 0.75, 0.2, 0.05, 0.01, 0.005, 0.6, true, 0},
         {0.75, 1.00, 0.2, 0.05, 0.01, 0.005, 0.6, true, 0}},
        8, 22);
}

// Where the outer marker is read, it reads the nested target as the reference one: the same
// frames (pose, noise seed) of H-1 and H-1N through the same estimator, paired. (MT-1N's outer
// gives the very same bits as MT-1: test_nested_render.)
TEST(NestedAccuracy, OuterReadsH1nAsItReadsH1) {
  Rig nested(Family::kH, Mode::kOuterOnly, nested_target(Family::kH));
  Rig reference(Family::kH, Mode::kNested, reference_target(Family::kH));
  std::mt19937_64 rng(23);
  BandStats a, b;
  double worst_pair_mm = 0;
  for (int i = 0; i < 24; ++i) {
    const double h = 0.5 + 2.1 * i / 23.0;  // 0.5–2.6 m: where the nested estimator reads H-1
    SceneOptions o;
    o.lateral_share = 0.1;
    const Scene s = landing_scene(rng, h, o);
    nested.est->reset();
    reference.est->reset();
    const VisionMeasurement mn = nested.run(s.request, static_cast<std::uint64_t>(i), 0);
    const VisionMeasurement mr = reference.run(s.request, static_cast<std::uint64_t>(i), 0);
    a.add(mn, s.truth, true, 0);
    b.add(mr, s.truth, true, 0);
    ASSERT_EQ(mn.ok(), mr.ok()) << h;
    if (mn.ok()) {
      const PoseError d = pose_error(mn.target_from_body, mr.target_from_body);
      if (std::fabs(d.e[5]) < 90) {
        worst_pair_mm = std::max(worst_pair_mm, 1e3 * std::hypot(d.e[0], d.e[1]));
      }
    }
  }
  std::printf("H-1N outer %s\nH-1 reference %s\nworst paired lateral difference %.3f mm\n",
              a.line().c_str(), b.line().c_str(), worst_pair_mm);
  EXPECT_EQ(a.found, b.found);
  EXPECT_GE(a.found, 23);
  for (int axis = 0; axis < 6; ++axis) {
    // Same accuracy: within 25 % (plus a floor far below the errors) of the reference's RMS.
    EXPECT_LT(a.rms(axis), 1.25 * b.rms(axis) + (axis < 3 ? 2e-5 : 2e-4)) << "axis " << axis;
  }
  EXPECT_LT(worst_pair_mm, 0.5);
}

// And the reverse: the inner H's estimator reads H-1N — its ink among H-1's edges, the
// crossbar's and the uprights' — as well as the inner H drawn alone (dark on a light textured
// deck: no H-1 around it), on the same poses in the inner H's band.
TEST(NestedAccuracy, InnerHReadsH1nAsItReadsTheInnerHAlone) {
  const TargetFile tf = nested_target(Family::kH);
  Rig nested(Family::kH, Mode::kInnerOnly, tf);
  TargetFile alone = tf;
  alone.target = tf.inner->target;
  alone.inner.reset();
  Rig single(Family::kH, Mode::kInnerOnly, tf);  // the same estimator, fed the frames below
  render::Renderer renderer(single.cam, alone);
  std::mt19937_64 rng(24);
  BandStats a, b;
  for (int i = 0; i < 16; ++i) {
    const double h = 0.1 + 0.3 * i / 15.0;
    Scene s = landing_scene(rng, h, SceneOptions{});
    nested.est->reset();
    VisionMeasurement mn = nested.run(s.request, static_cast<std::uint64_t>(i), 0);
    // The inner H drawn alone (dark-on-light: the renderer inks it at deck_dn on a "deck" of
    // paint_dn, that deck's texture).
    // The same view: the body's pose in the inner frame I, which is the alone target's own.
    render::RenderRequest r = s.request;
    const Pose I_T = tf.inner->target_from_inner.inverse();
    r.target_from_body = I_T * s.request.target_from_body;
    if (r.target_from_body_end) {
      r.target_from_body_end = I_T * *s.request.target_from_body_end;
    }
    renderer.render_into(r, single.frame);
    single.est->reset();
    VisionMeasurement ms = single.est->process(single.view(), static_cast<std::uint64_t>(i), 0);
    for (VisionMeasurement* m : {&mn, &ms}) {
      if (m->ok()) {
        m->target_from_body = nested.to_target(m->target_from_body);
      }
    }
    a.add(mn, s.truth, true, 1);
    b.add(ms, s.truth, true, 1);
  }
  std::printf("inner H on H-1N %s\ninner H alone   %s\n", a.line().c_str(), b.line().c_str());
  EXPECT_GE(a.found, b.found);
  EXPECT_GE(a.found, 15);
  for (int axis = 0; axis < 6; ++axis) {
    EXPECT_LT(a.rms(axis), 1.5 * b.rms(axis) + (axis < 3 ? 5e-4 : 0.1)) << "axis " << axis;
  }
}

// Rises and falls through the handover band at 0.2 m/s, 30 fps: every frame read, both
// switches made, and at each switch the step of the pose (minus the truth's) within the noise
// of the frames around it.
void down_and_up(Family f, double top, double bottom) {
  Rig rig(f, Mode::kNested, nested_target(f));
  std::mt19937_64 rng(f == Family::kMoire ? 31 : 32);
  SceneOptions o;
  o.any_yaw = false;
  o.yaw_deg = f == Family::kMoire ? 35 : 60;
  o.lateral_share = 0;
  o.lateral_min_m = 0;
  const double v = 0.2, dt = 1.0 / 30;
  const int half = static_cast<int>((top - bottom) / (v * dt));
  std::vector<Vec3> step;
  std::vector<double> marker;
  std::vector<bool> ok;
  Vec3 last_err = Vec3::Zero();
  int found = 0;
  // A slow lateral drift and tilt wobble, so the truth moves between frames too.
  for (int i = 0; i <= 2 * half; ++i) {
    const double h = i <= half ? top - v * dt * i : bottom + v * dt * (i - half);
    Scene s = landing_scene(rng, h, o);
    const double ph = 0.2 * i * dt;
    s.truth.p.x() += 0.01 * std::sin(ph);
    s.truth.p.y() += 0.008 * std::cos(1.3 * ph);
    s.request.target_from_body = s.truth;
    s.request.target_from_body_end.reset();
    const VisionMeasurement m =
        rig.run(s.request, static_cast<std::uint64_t>(i), static_cast<std::int64_t>(i * dt * 1e9));
    ok.push_back(m.ok());
    marker.push_back(m.ok() ? marker_of(rig, m) : -1);
    Vec3 err = Vec3::Zero();
    if (m.ok()) {
      ++found;
      err = m.target_from_body.p - s.truth.p;
      if (f == Family::kH && heading_agreement(m.target_from_body.R, s.truth.R) < 0) {
        // The chain's twin (yaw unanchored): the position of the twin of the truth.
        err = m.target_from_body.p - Vec3(-s.truth.p.x(), -s.truth.p.y(), s.truth.p.z());
      }
    }
    step.push_back(err - last_err);
    last_err = err;
  }
  const int n = static_cast<int>(ok.size());
  // H-1N since the integrity work of issue 18 (the H's history dropped past its validity, then
  // a first frame): 7 of 134 frames lost in the handover band (0.33–0.39 m: the outer H cut by
  // the frame, the inner ~60 px), and with them the switch down to the inner is not seen between
  // two read frames. Open (issue 20 note); asserted here as measured, so it cannot get worse.
  const int may_lose = f == Family::kH ? 8 : 1;
  EXPECT_GE(found, n - may_lose);
  int switches = 0;
  for (int i = 1; i < n; ++i) {
    if (!ok[static_cast<std::size_t>(i)] || !ok[static_cast<std::size_t>(i - 1)] ||
        marker[static_cast<std::size_t>(i)] == marker[static_cast<std::size_t>(i - 1)]) {
      continue;
    }
    ++switches;
    // The noise: RMS of the steps of the 30 frames on either side that are not switches.
    double ss = 0;
    int k = 0;
    for (int j = std::max(1, i - 30); j < std::min(n, i + 31); ++j) {
      if (j != i && ok[static_cast<std::size_t>(j)] && ok[static_cast<std::size_t>(j - 1)] &&
          marker[static_cast<std::size_t>(j)] == marker[static_cast<std::size_t>(j - 1)]) {
        ss += step[static_cast<std::size_t>(j)].squaredNorm();
        ++k;
      }
    }
    const double noise = std::sqrt(ss / std::max(k, 1));
    const double jump = step[static_cast<std::size_t>(i)].norm();
    std::printf("%s switch at frame %d (%s): step %.3f mm, noise %.3f mm\n",
                f == Family::kMoire ? "MT-1N" : "H-1N", i,
                marker[static_cast<std::size_t>(i)] == 1 ? "to inner" : "to outer", 1e3 * jump,
                1e3 * noise);
    EXPECT_LT(jump, 4 * noise + 2e-4) << "frame " << i;
  }
  EXPECT_GE(switches, f == Family::kH ? 1 : 2);
  EXPECT_EQ(marker.front(), 0);
  EXPECT_EQ(marker[static_cast<std::size_t>(half)], 1);
  EXPECT_EQ(marker.back(), 0);
}

TEST(NestedHandover, Mt1nDownAndUpWithoutAJump) {
  down_and_up(Family::kMoire, 0.62, 0.2);
}

TEST(NestedHandover, H1nDownAndUpWithoutAJump) {
  down_and_up(Family::kH, 0.7, 0.25);
}

// Frames of a descent in shuffled order (their own capture times): each reads as it does alone
// (a fresh estimator): the history never stands in for the frame. Then the same frames with
// times 1/30 s apart, so the history is recent but wrong: every frame is still read, from the
// marker its own pose calls for, as well as alone.
void shuffled(Family f) {
  Rig rig(f, Mode::kNested, nested_target(f));
  Rig fresh(f, Mode::kNested, nested_target(f));  // its estimator only
  std::mt19937_64 rng(f == Family::kMoire ? 41 : 42);
  const double top = f == Family::kMoire ? 0.6 : 0.8;
  std::vector<Scene> scenes;
  scenes.reserve(24);
  for (int i = 0; i < 24; ++i) {
    scenes.push_back(landing_scene(rng, top - (top - 0.08) * i / 23.0, SceneOptions{}));
  }
  std::vector<int> order(scenes.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = static_cast<int>(i);
  }
  std::shuffle(order.begin(), order.end(), rng);
  int same = 0, close_in_time = 0;
  BandStats alone, packed;
  for (int pass = 0; pass < 2; ++pass) {
    rig.est->reset();
    std::int64_t prev_t = -1'000'000'000'000;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const int i = order[k];
      const Scene& s = scenes[static_cast<std::size_t>(i)];
      // Pass 0: each frame at its descent time (1 s apart); pass 1: 1/30 s apart in this order.
      const std::int64_t t =
          pass == 0 ? 1'000'000'000LL * i : static_cast<std::int64_t>(k) * 33'333'333;
      const VisionMeasurement m = rig.run(s.request, k, t);
      fresh.est->reset();
      const VisionMeasurement r = fresh.est->process(rig.view(), k, t);  // the same frame
      ASSERT_EQ(m.ok(), r.ok()) << "frame " << i << " pass " << pass;
      if (pass == 0) {
        alone.add(r, s.truth, f == Family::kH, marker_of(fresh, r));
        if (std::llabs(t - prev_t) <= 500'000'000) {
          ++close_in_time;  // the prediction may order the markers differently
        } else if (m.ok()) {
          EXPECT_EQ(m.target_from_body.p, r.target_from_body.p) << "frame " << i;
          ++same;
        }
      } else {
        packed.add(m, s.truth, f == Family::kH, marker_of(rig, m));
        if (m.ok()) {
          // The marker its own pose calls for, outside the hysteresis band, and as accurate.
          const PoseError e = pose_error(m.target_from_body, s.truth);
          const PoseError ea = pose_error(r.target_from_body, s.truth);
          if (std::fabs(e.e[5]) < 90 && std::fabs(ea.e[5]) < 90) {
            EXPECT_LT(std::hypot(e.e[0], e.e[1]), 3 * std::hypot(ea.e[0], ea.e[1]) + 1e-3)
                << "frame " << i;
          }
        }
      }
      prev_t = t;
    }
  }
  std::printf(
      "%s shuffled: %d frames identical to alone (%d close in time)\n alone  %s\n packed %s\n",
      f == Family::kMoire ? "MT-1N" : "H-1N", same, close_in_time, alone.line().c_str(),
      packed.line().c_str());
  EXPECT_GE(same, 20);
  EXPECT_EQ(packed.found, alone.found);
}

TEST(NestedShuffled, Mt1nFramesInAnyOrderReadAsAlone) {
  shuffled(Family::kMoire);
}

TEST(NestedShuffled, H1nFramesInAnyOrderReadAsAlone) {
  shuffled(Family::kH);
}

}  // namespace
}  // namespace deckhand::nested::test
