#include "vision/nested/nested_settings.h"

#include "vision/hmarker/hmarker_settings.h"

namespace deckhand::nested {

NestedConfig read_nested_settings(TableReader& t) {
  NestedConfig c;
  if (t.has("leave_margin_px")) {
    c.leave_margin_px = t.number("leave_margin_px", -1000.0, 1000.0);
  }
  if (t.has("return_margin_px")) {
    c.return_margin_px = t.number("return_margin_px", -1000.0, 1000.0);
  }
  if (c.leave_margin_px && c.return_margin_px && !(*c.return_margin_px > *c.leave_margin_px)) {
    t.fail("return_margin_px", "must be larger than leave_margin_px (the hysteresis band)");
  }
  if (t.has("inner_min_size_px")) {
    c.inner_min_size_px = t.number("inner_min_size_px", 1.0, 10000.0);
  }
  c.prediction_max_age_s = t.number_or("prediction_max_age_s", c.prediction_max_age_s, 0.0, 10.0);
  c.history_max_gap_s = t.number_or("history_max_gap_s", c.history_max_gap_s, 0.0, 10.0);
  c.retry_after_failure_s =
      t.number_or("retry_after_failure_s", c.retry_after_failure_s, 0.0, 10.0);
  if (t.has("inner_history")) {
    c.inner_history = t.boolean("inner_history");
  }
  if (t.has("inner_min_altitude_m")) {
    c.inner_min_altitude_m = t.number("inner_min_altitude_m", 0.01, 100.0);
  }
  if (t.has("inner_max_altitude_m")) {
    c.inner_max_altitude_m = t.number("inner_max_altitude_m", 0.01, 100.0);
  }
  if (c.inner_min_altitude_m && c.inner_max_altitude_m &&
      !(*c.inner_max_altitude_m > *c.inner_min_altitude_m)) {
    t.fail("inner_max_altitude_m", "must be greater than inner_min_altitude_m");
  }
  if (t.has("inner_cascade_file")) {
    std::string path = t.string("inner_cascade_file");
    if (!path.empty() && path[0] != '/') {
      const std::string& src = t.source();
      const auto slash = src.find_last_of('/');
      if (slash != std::string::npos) {
        path = src.substr(0, slash + 1) + path;
      }
    }
    c.inner_cascade = hmarker::load_cascade_file(path);
  }
  t.finish();
  return c;
}

}  // namespace deckhand::nested
