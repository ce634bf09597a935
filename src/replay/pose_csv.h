#pragma once
// The replay output (SPEC §6): `frame,t_ns,status,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg`, then
// `flags` (hex), the 1σ columns, the estimator's extra columns and, on request, per-stage times.
// Numbers are printed with fixed decimals chosen by the column's unit suffix (_m: 6, _deg: 5,
// _rad: 6, _px: 3, _us: 1, none: integer), NaN as an empty cell, and "-0" as "0", so the text
// depends only on the doubles — which are bit-identical on every build (docs/replay.md).
//
// Thread-bound; owns the output FILE (not copyable).
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vision/pose_estimator.h"

namespace deckhand::replay {

// Appends v with `decimals` places (−0 printed as 0; NaN as nothing).
void append_fixed(std::string* out, double v, int decimals);
// Decimals for a column by its name's unit suffix.
int decimals_for(std::string_view column);

class PoseCsvWriter {
 public:
  PoseCsvWriter(std::FILE* out, std::span<const std::string_view> extra_columns,
                std::span<const std::string_view> stage_names, bool timings);
  void header();
  void row(const VisionMeasurement& m);
  bool ok() const noexcept { return ok_; }

 private:
  std::FILE* out_;
  std::vector<std::string> extra_;
  std::vector<int> extra_decimals_;
  std::vector<std::string> stages_;
  bool timings_;
  bool ok_ = true;
  std::string line_;
};

}  // namespace deckhand::replay
