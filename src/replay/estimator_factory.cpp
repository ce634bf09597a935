#include "replay/estimator_factory.h"

#include <stdexcept>

#include "vision/hmarker/hmarker_estimator.h"
#include "vision/moire/moire_estimator.h"
#include "vision/nested/nested_factory.h"

namespace deckhand::replay {

EstimatorSettings read_estimator_settings(TableReader& root) {
  EstimatorSettings s;
  if (auto t = root.optional_table("moire")) {
    s.moire = moire::read_moire_settings(*t);
  }
  if (auto t = root.optional_table("hmarker")) {
    s.hmarker = hmarker::read_hmarker_settings(*t);
  }
  if (auto t = root.optional_table("nested")) {
    s.nested = nested::read_nested_settings(*t);
  }
  return s;
}

std::unique_ptr<PoseEstimator> make_estimator(const CameraFile& camera, const TargetFile& target,
                                              const EstimatorSettings& settings,
                                              const CameraMount& mount) {
  if (target.is_nested()) {
    return nested::make_nested_estimator(camera, target, settings.moire, settings.hmarker,
                                         settings.nested, mount);
  }
  if (target.is_moire()) {
    return std::make_unique<moire::MoireEstimator>(
        camera.model, camera.sensor, std::get<MoireTarget>(target.target), mount, settings.moire);
  }
  if (const auto* h = std::get_if<HMarkerTarget>(&target.target)) {
    return std::make_unique<hmarker::HMarkerEstimator>(camera, *h, settings.hmarker, mount);
  }
  throw std::invalid_argument(target.source +
                              ": no estimator for this kind of target in this build");
}

}  // namespace deckhand::replay
