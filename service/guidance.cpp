#include "service/guidance.h"

namespace headcast::service {

Guidance guidance_for(const std::array<bool, 3>& filled, bool finished) {
  if (finished) return {GuidanceArrow::kDone, "your avatar is ready"};
  if (!filled[0]) return {GuidanceArrow::kLookAtCamera, "look straight at the camera"};
  // The LEFT slot (yaw ~ -30) shows the subject's left cheek: the head turned to its right.
  if (!filled[1]) return {GuidanceArrow::kTurnRight, "turn your head slowly to your right"};
  if (!filled[2]) return {GuidanceArrow::kTurnLeft, "turn your head slowly to your left"};
  return {GuidanceArrow::kHoldStill, "all views captured; refining"};
}

}  // namespace headcast::service
