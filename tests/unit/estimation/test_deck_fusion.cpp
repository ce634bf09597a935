// The range camera's deck plane in the filters (issue 11): while the marker is lost close to the
// deck, height and tilt from the plane keep the estimate on the truth; bad samples are rejected
// and counted; outliers are gated; it allocates nothing.
#include <gtest/gtest.h>

#include <random>

#include "core/alloc_counter.h"
#include "run_helpers.h"

namespace deckhand::est {
namespace {

using sim::Event;

// The sim's rangefinder events, turned into deck-plane samples (height, roll, pitch of the truth
// plus noise, as the fit reports them), and the vision poses of [t0, t1) removed.
std::vector<Event> deck_stream(const EkfConfig& c, std::uint64_t seed, double t0_s, double t1_s,
                               std::vector<DeckPlaneSample>& deck_of_event) {
  sim::SimConfig s;
  s.seed = seed;
  s.duration_s = 12.0;
  s.range_rate_hz = 20.0;
  std::vector<Event> events = sim::simulate(s, c);
  std::erase_if(events, [&](const Event& e) {
    return e.kind == Event::Kind::kVision && e.truth.t_ns >= sim::to_ns(t0_s) &&
           e.truth.t_ns < sim::to_ns(t1_s);
  });
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  deck_of_event.assign(events.size(), DeckPlaneSample{});
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    if (e.kind != Event::Kind::kRange) {
      continue;
    }
    DeckPlaneSample d;
    d.t_ns = e.range.t_ns;
    d.sigma = Vec3(0.004, deg_to_rad(0.4), deg_to_rad(0.4));
    d.height_m = -e.truth.p(2) + d.sigma(0) * n01(rng);
    d.roll_rad = e.truth.e.roll_rad + d.sigma(1) * n01(rng);
    d.pitch_rad = e.truth.e.pitch_rad + d.sigma(2) * n01(rng);
    deck_of_event[i] = d;
  }
  return events;
}

struct OutageErrors {
  double z_rms = 0, tilt_rms = 0;
};

OutageErrors run(StateEstimator& est, const std::vector<Event>& events,
                 const std::vector<DeckPlaneSample>& deck, bool use_deck, double t0_s,
                 double t1_s) {
  double z2 = 0, tilt2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    switch (e.kind) {
      case Event::Kind::kImu:
        est.add_imu(e.imu);
        if (e.truth.t_ns >= sim::to_ns(t0_s) && e.truth.t_ns < sim::to_ns(t1_s)) {
          const NavState& nav = est.nav();
          z2 += std::pow(nav.p_TB(2) - e.truth.p(2), 2);
          tilt2 += std::pow(nav.attitude.roll_rad - e.truth.e.roll_rad, 2) +
                   std::pow(nav.attitude.pitch_rad - e.truth.e.pitch_rad, 2);
          ++n;
        }
        break;
      case Event::Kind::kVision: est.add_vision(e.vision); break;
      case Event::Kind::kRange:
        if (use_deck) {
          est.add_deck_plane(deck[i]);
        }
        break;
    }
  }
  return {std::sqrt(z2 / n), std::sqrt(tilt2 / (2 * n))};
}

EkfConfig config(FilterKind f) {
  EkfConfig c;
  c.filter = f;
  return c;
}

TEST(DeckFusion, ErrorStateHoldsHeightAndTiltThroughAMarkerOutage) {
  const EkfConfig c = config(FilterKind::kErrorState);
  std::vector<DeckPlaneSample> deck;
  const std::vector<Event> events = deck_stream(c, 31, 5.0, 9.0, deck);
  StateEstimator without(c), with(c);
  const OutageErrors a = run(without, events, deck, false, 5.0, 9.0);
  const OutageErrors b = run(with, events, deck, true, 5.0, 9.0);
  std::printf("4 s without the marker: z RMS %.1f mm → %.1f mm, tilt RMS %.3f° → %.3f°\n",
              1e3 * a.z_rms, 1e3 * b.z_rms, rad_to_deg(a.tilt_rms), rad_to_deg(b.tilt_rms));
  EXPECT_LT(b.z_rms, 0.01);
  EXPECT_LT(b.z_rms, 0.25 * a.z_rms);
  EXPECT_LT(b.tilt_rms, deg_to_rad(0.5));
  EXPECT_LE(b.tilt_rms, a.tilt_rms);
  const FusionCounters& k = with.nav().counters;
  EXPECT_GT(k.deck_accepted, 200u);
  EXPECT_EQ(k.deck_rejected, 0u);
}

TEST(DeckFusion, PerAxisFusesTheHeight) {
  const EkfConfig c = config(FilterKind::kPerAxis);
  std::vector<DeckPlaneSample> deck;
  const std::vector<Event> events = deck_stream(c, 32, 5.0, 9.0, deck);
  StateEstimator without(c), with(c);
  const OutageErrors a = run(without, events, deck, false, 5.0, 9.0);
  const OutageErrors b = run(with, events, deck, true, 5.0, 9.0);
  EXPECT_LT(b.z_rms, 0.25 * a.z_rms);
  EXPECT_GT(with.nav().counters.deck_accepted, 200u);
}

TEST(DeckFusion, BadAndOutlyingSamples) {
  const EkfConfig c = config(FilterKind::kErrorState);
  std::vector<DeckPlaneSample> deck;
  const std::vector<Event> events = deck_stream(c, 33, 100.0, 100.0, deck);
  StateEstimator est(c);
  ASSERT_TRUE(allocation_counter_active());
  std::size_t ranges = 0;
  AllocationScope scope;  // the estimator allocated its buffers in its constructor
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    if (e.kind == Event::Kind::kImu) {
      est.add_imu(e.imu);
    } else if (e.kind == Event::Kind::kVision) {
      est.add_vision(e.vision);
    } else if (++ranges == 100) {
      DeckPlaneSample bad = deck[i];
      bad.height_m = std::nan("");
      EXPECT_EQ(est.add_deck_plane(bad), InputResult::kRejected);
      bad = deck[i];
      bad.sigma(1) = -1.0;
      EXPECT_EQ(est.add_deck_plane(bad), InputResult::kRejected);
      DeckPlaneSample far = deck[i];
      far.height_m += 0.5;  // a box on the deck, or the wrong plane
      est.add_deck_plane(far);
      DeckPlaneSample steep = deck[i];
      steep.roll_rad = deg_to_rad(60.0);  // beyond deck_max_tilt_deg
      est.add_deck_plane(steep);
    } else if (ranges > 40) {  // after initialisation (2 s): before it, samples count invalid
      est.add_deck_plane(deck[i]);
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(est.input_counters().deck_invalid, 2u);
  const FusionCounters& k = est.nav().counters;
  EXPECT_EQ(k.deck_rejected, 1u);
  EXPECT_EQ(k.deck_invalid, 1u);
  EXPECT_GT(k.deck_accepted, 150u);  // 12 s at 20 Hz, from 2 s on
}

}  // namespace
}  // namespace deckhand::est
