#include "core/landmarks/mesh_ibug68.h"

namespace headcast {

// Index i holds the mesh point for iBUG landmark i+1. "Right" is the subject's right
// (image left in a frontal view), as in iBUG.
//
// The contours (jaw, nose ridge, lips) are iBUG's even spacing along MediaPipe's own
// contour chains in the canonical face geometry, computed by
// tools/mediapipe/derive_ibug68.py from data/mediapipe/canonical_face.obj (no test image
// involved); the single points (contour ends, brows, eye corners and lids, nose base) are
// the MediaPipe vertices of those features. On the head-turn renders this table's mean NME
// is 5.3 % against 6.9 % for the table commonly circulated (jaw 58, 172, 136, 150, 152 ...),
// whose lower jaw points sit too high.
const std::array<int, 68> kMeshToIbug68 = {
    // 1-17 jaw, from the subject's right ear via the chin (9 = 152) to the left ear
    127, 234, 93, 132, 58, 136, 150, 176, 152, 400, 379, 365, 288, 361, 323, 454, 356,
    // 18-22 right brow (outer to inner), 23-27 left brow (inner to outer)
    70, 63, 105, 66, 107, 336, 296, 334, 293, 300,
    // 28-31 nose ridge (top to tip), 32-36 nose base (right to left)
    168, 197, 195, 4, 75, 97, 2, 326, 305,
    // 37-42 right eye (outer corner, upper lid, inner corner, lower lid)
    33, 160, 158, 133, 153, 144,
    // 43-48 left eye (inner corner, upper lid, outer corner, lower lid)
    362, 385, 387, 263, 373, 380,
    // 49-60 outer lips (right corner, upper, left corner, lower)
    61, 40, 37, 0, 267, 270, 291, 321, 314, 17, 84, 91,
    // 61-68 inner lips (right corner, upper, left corner, lower)
    78, 81, 13, 311, 308, 402, 14, 178};

}  // namespace headcast
