#pragma once
// Ground truth beside a dump (`deckhand render` writes FILE.truth.csv): the body pose in T per
// frame, so a replay can say how far its poses are from the truth. The first eight columns are
// frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg (further columns are ignored). Strict like
// the other sidecars: the first fault stops the parse and is reported with FILE:LINE; the rows
// before it are kept. Value types and free functions; reentrant.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "replay/input_error.h"

namespace deckhand::replay {

struct TruthRow {
  std::uint64_t frame = 0;
  double xyz_m[3] = {0, 0, 0};
  double rpy_deg[3] = {0, 0, 0};
};

struct TruthFile {
  std::vector<TruthRow> rows;  // the good prefix, frames strictly increasing
  std::optional<InputError> error;
};
TruthFile parse_truth(const std::string& text, const std::string& name);
TruthFile read_truth(const std::string& path);

// Accumulates measured-vs-truth errors frame by frame (frames are matched by number).
class TruthComparison {
 public:
  explicit TruthComparison(TruthFile truth) : truth_(std::move(truth)) {}

  // One measured pose (ok frames only). Frames without a truth row are counted, not compared.
  void add(std::uint64_t frame, const double xyz_m[3], const double rpy_deg[3]);

  struct Figures {
    std::uint64_t compared = 0, without_truth = 0;
    double rmse_xyz_m[3] = {0, 0, 0};
    double max_xyz_m[3] = {0, 0, 0};
    double rmse_rpy_deg[3] = {0, 0, 0};
    double max_rpy_deg[3] = {0, 0, 0};
  };
  Figures figures() const;
  const TruthFile& truth() const noexcept { return truth_; }

 private:
  TruthFile truth_;
  std::size_t cursor_ = 0;
  std::uint64_t compared_ = 0, without_truth_ = 0;
  double sum_sq_[6] = {0, 0, 0, 0, 0, 0};
  double max_[6] = {0, 0, 0, 0, 0, 0};
};

}  // namespace deckhand::replay
