#include "core/tracking/slot.h"

namespace headcast {

const char* slot_name(Slot s) {
  switch (s) {
    case Slot::kFrontal: return "frontal";
    case Slot::kLeft: return "left";
    case Slot::kRight: return "right";
  }
  return "unknown";
}

}  // namespace headcast
