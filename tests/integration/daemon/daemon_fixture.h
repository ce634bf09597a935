#pragma once
// A short rendered MT-1 dump for the daemon tests: the body hovers level 0.6 m over the target
// (so a hover-consistent simulated IMU agrees with it), 30 fps, a few distinct renders (sensor
// noise seeds) repeated to make `frames` frames, with its .ts.csv. Rendered once per process.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "targets/target_file.h"
#include "tests/unit/moire/moire_scenes.h"

namespace deckhand::test {

inline const std::string kDaemonCamera =
    std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-moire.toml";
inline const std::string kDaemonTarget =
    std::string(DECKHAND_SOURCE_DIR) + "/config/targets/mt1.toml";
inline const std::string kDaemonConfig = std::string(DECKHAND_SOURCE_DIR) + "/config/deckhand.toml";

// Writes DIR/hover.raw (+ .ts.csv) unless present; returns the dump path.
inline std::string hover_dump(const std::string& dir, int frames = 90, int distinct = 3) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const std::string path = dir + "/hover.raw";
  if (fs::exists(path) && fs::exists(path + ".ts.csv")) {
    return path;
  }
  const CameraFile cam = load_camera_file(kDaemonCamera);
  const TargetFile target = load_target_file(kDaemonTarget);
  render::Renderer r(cam, target);
  std::vector<std::vector<std::uint8_t>> renders;
  for (int k = 0; k < distinct; ++k) {
    render::RenderRequest req;
    req.target_from_body = moire::test::pose_from(0.01, -0.02, -0.6, 0.0, 0.0, 10.0);
    req.seed = 900 + static_cast<std::uint64_t>(k);
    renders.push_back(r.render(req));
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream dump(tmp, std::ios::binary);
    std::ofstream ts(path + ".ts.csv");
    ts << "frame,t_ns\n";
    for (int i = 0; i < frames; ++i) {
      const auto& f = renders[static_cast<std::size_t>(i % distinct)];
      dump.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
      ts << i << "," << 5'000'000'000LL + 33'333'333LL * i << "\n";
    }
  }
  fs::rename(tmp, path);
  return path;
}

// Channel widths [µs] of every frame in a file-emitter timeline (frame,edge,t_ns,level): channel
// i runs from leading edge 2i to leading edge 2i+2.
inline std::map<long long, std::vector<double>> ppm_frames(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::map<long long, std::vector<long long>> edges;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f, e, t, l;
    std::getline(ss, f, ',');
    std::getline(ss, e, ',');
    std::getline(ss, t, ',');
    std::getline(ss, l, ',');
    edges[std::stoll(f)].push_back(std::stoll(t));
  }
  std::map<long long, std::vector<double>> out;
  for (const auto& [frame, ts] : edges) {
    std::vector<double> widths;
    for (std::size_t i = 0; i + 2 < ts.size(); i += 2) {
      widths.push_back(static_cast<double>(ts[i + 2] - ts[i]) * 1e-3);
    }
    out[frame] = widths;
  }
  return out;
}

}  // namespace deckhand::test
