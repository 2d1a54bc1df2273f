#include "core/tracking/tracking_types.h"

namespace headcast {

const char* tracking_state_name(TrackingState s) {
  switch (s) {
    case TrackingState::kSearching: return "searching";
    case TrackingState::kTracking: return "tracking";
  }
  return "unknown";
}

}  // namespace headcast
