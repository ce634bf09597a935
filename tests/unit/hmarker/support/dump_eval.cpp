#include "dump_eval.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace deckhand::hmarker::test {

namespace {

std::vector<std::vector<double>> read_csv(const std::string& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ": cannot open");
  }
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);  // header
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) {
      continue;
    }
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      row.push_back(std::stod(cell));
    }
    if (row.size() < columns) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected " +
                               std::to_string(columns) + " columns");
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

FrameSet load_dump(const std::string& path, int width, int height) {
  FrameSet s;
  s.width = width;
  s.height = height;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path + ": cannot open");
  }
  const std::size_t size = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  for (;;) {
    std::vector<std::uint8_t> f(size);
    if (!in.read(reinterpret_cast<char*>(f.data()), static_cast<std::streamsize>(size))) {
      break;
    }
    s.frames.push_back(std::move(f));
  }
  for (const auto& r : read_csv(path + ".ts.csv", 2)) {
    s.t_ns.push_back(static_cast<std::int64_t>(r[1]));
  }
  for (const auto& r : read_csv(path + ".truth.csv", 8)) {
    Pose p;
    p.p = Vec3(r[2], r[3], r[4]);
    p.R = rotation_from_euler({deg_to_rad(r[5]), deg_to_rad(r[6]), deg_to_rad(r[7])});
    s.truth.push_back(p);
  }
  if (s.t_ns.size() != s.frames.size() || s.truth.size() != s.frames.size()) {
    throw std::runtime_error(path + ": " + std::to_string(s.frames.size()) + " frames, " +
                             std::to_string(s.t_ns.size()) + " stamps, " +
                             std::to_string(s.truth.size()) + " truth rows");
  }
  return s;
}

std::vector<FrameResult> run_order(PoseEstimator& est, const FrameSet& set,
                                   const std::vector<std::size_t>& order,
                                   const std::vector<std::int64_t>& t_ns, bool reset_each) {
  std::vector<FrameResult> out;
  out.reserve(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (reset_each) {
      est.reset();
    }
    FrameResult r;
    r.index = i;
    const std::int64_t t = t_ns.empty() ? set.t_ns[i] : t_ns[k];
    r.m = est.process(make_view(set.frames[i], PixelFormat::kGrey, set.width, set.height),
                      static_cast<std::uint64_t>(i), t);
    if (r.m.ok()) {
      r.e = pose_error(r.m.target_from_body, set.truth[i]);
    }
    out.push_back(r);
  }
  return out;
}

std::vector<std::size_t> shuffled(std::size_t n, std::uint64_t seed) {
  std::vector<std::size_t> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = i;
  }
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng() % i);
    std::swap(v[i - 1], v[j]);
  }
  return v;
}

double output_sigma(const VisionMeasurement& m, int axis) {
  return std::sqrt(std::max(m.covariance(axis, axis), 0.0));
}

double error_of(const PoseError& e, int axis) {
  const double v[6] = {e.x_m, e.y_m, e.z_m, e.roll_rad, e.pitch_rad, e.yaw_rad};
  return v[axis];
}

SigmaStats sigma_stats(const std::vector<FrameResult>& r, double scale) {
  SigmaStats s;
  std::array<std::vector<double>, 6> ratios;
  for (const FrameResult& f : r) {
    if (!f.m.ok()) {
      continue;
    }
    ++s.n;
    for (int a = 0; a < 6; ++a) {
      ratios[static_cast<std::size_t>(a)].push_back(std::abs(error_of(f.e, a)) /
                                                    (scale * output_sigma(f.m, a)));
    }
  }
  for (std::size_t a = 0; a < 6; ++a) {
    auto& v = ratios[a];
    if (v.empty()) {
      continue;
    }
    std::sort(v.begin(), v.end());
    s.median_ratio[a] =
        v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    s.within5[a] = double(std::count_if(v.begin(), v.end(), [](double x) { return x <= 5; })) /
                   double(v.size());
    s.max_ratio[a] = v.back();
  }
  return s;
}

}  // namespace deckhand::hmarker::test
