#pragma once
// An independent PPM decoder for the tests: it knows nothing of the firmware or of
// rc/ppm_timeline, only the PPM definition (PROTOCOLS.md): frames are pulse starts spaced by
// the channel values, closed by a sync gap longer than any slot.
#include <cstdint>
#include <vector>

namespace deckhand::test {

struct LevelChange {
  double t_us = 0.0;
  int level = 0;  // level after the change
};

struct DecodedFrame {
  double start_us = 0.0;
  std::vector<double> channels_us;  // pulse start to next pulse start
  std::vector<double> pulses_us;    // width of each active pulse (separators), incl. the sync one
};

// Frames whose sync gap is complete by `end_us`. A gap ≥ sync_min_us ends a frame.
inline std::vector<DecodedFrame> decode_ppm(const std::vector<LevelChange>& changes, bool idle_high,
                                            double end_us, double sync_min_us = 2500.0) {
  const int active = idle_high ? 0 : 1;
  struct Pulse {
    double start, end;
  };
  std::vector<Pulse> pulses;
  for (std::size_t i = 0; i < changes.size(); ++i) {
    if (changes[i].level == active) {
      const double end = i + 1 < changes.size() ? changes[i + 1].t_us : end_us;
      pulses.push_back({changes[i].t_us, end});
    }
  }
  std::vector<DecodedFrame> frames;
  DecodedFrame cur;
  bool open = false;
  for (std::size_t j = 0; j < pulses.size(); ++j) {
    if (!open) {
      cur = DecodedFrame{};
      cur.start_us = pulses[j].start;
      open = true;
    }
    cur.pulses_us.push_back(pulses[j].end - pulses[j].start);
    const double next = j + 1 < pulses.size() ? pulses[j + 1].start : end_us;
    const double gap = next - pulses[j].start;
    if (gap >= sync_min_us) {
      frames.push_back(cur);
      open = false;
    } else {
      cur.channels_us.push_back(gap);
    }
  }
  return frames;
}

}  // namespace deckhand::test
