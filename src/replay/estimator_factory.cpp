#include "replay/estimator_factory.h"

#include <stdexcept>

#include "vision/moire/moire_estimator.h"

namespace deckhand::replay {

EstimatorSettings read_estimator_settings(TableReader& root) {
  EstimatorSettings s;
  if (auto t = root.optional_table("moire")) {
    s.moire = moire::read_moire_settings(*t);
  }
  return s;
}

std::unique_ptr<PoseEstimator> make_estimator(const CameraFile& camera, const TargetFile& target,
                                              const EstimatorSettings& settings,
                                              const CameraMount& mount) {
  if (target.is_moire()) {
    return std::make_unique<moire::MoireEstimator>(
        camera.model, camera.sensor, std::get<MoireTarget>(target.target), mount, settings.moire);
  }
  // h-marker: the H-marker estimator (issue of seed 001) adds its branch here.
  throw std::invalid_argument(target.source +
                              ": no estimator for this kind of target in this build");
}

}  // namespace deckhand::replay
