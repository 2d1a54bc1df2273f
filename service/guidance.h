#pragma once
// What the person in front of the camera should do next, from which slots are filled:
// one line of text and the way an arrow points. The pipeline's session message and the
// SessionStatus guidance fields (the kiosk and phone pages) both come from here.
#include <array>
#include <string>

namespace headcast::service {

enum class GuidanceArrow {
  kLookAtCamera = 1,
  kTurnLeft = 2,
  kTurnRight = 3,
  kHoldStill = 4,
  kDone = 5
};

struct Guidance {
  GuidanceArrow arrow;
  std::string text;
};

// filled: frontal, left (camera sees the left cheek: the head turned to its right), right.
Guidance guidance_for(const std::array<bool, 3>& filled, bool finished);

}  // namespace headcast::service
