#include "vision/pose_estimator.h"

namespace deckhand {

std::string_view to_string(VisionStatus s) noexcept {
  switch (s) {
    case VisionStatus::kOk: return "ok";
    case VisionStatus::kLost: return "lost";
  }
  return "lost";
}

}  // namespace deckhand
