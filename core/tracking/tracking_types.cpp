#include "core/tracking/tracking_types.h"

namespace headcast {

const char* tracking_state_name(TrackingState s) {
  switch (s) {
    case TrackingState::kSearching: return "searching";
    case TrackingState::kTracking: return "tracking";
  }
  return "unknown";
}

const char* slot_name(Slot s) {
  switch (s) {
    case Slot::kFrontal: return "frontal";
    case Slot::kLeft: return "left";
    case Slot::kRight: return "right";
  }
  return "unknown";
}

}  // namespace headcast
