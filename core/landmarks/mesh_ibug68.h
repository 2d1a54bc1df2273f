#pragma once
// Which of MediaPipe's 468 face-mesh points stands for each of the 68 iBUG / Multi-PIE
// landmarks, made from MediaPipe's canonical geometry (mesh_ibug68.cpp says how): mesh
// vertices on the jaw line, brows' upper edge, nose ridge and base, eyelid corners
// and midpoints, outer and inner lip contours. Its error against exact iBUG points on
// renders is measured in tests/core/landmarks/mesh_landmark_detector_test.cpp and
// docs/EVALUATION.md. The jaw points are fixed vertices of the face, whereas iBUG's jaw
// follows the visible outline of a turned head, so on turned heads the far-side jaw
// points differ most.
#include <array>

namespace headcast {

extern const std::array<int, 68> kMeshToIbug68;

}  // namespace headcast
