#include "core/landmarks/mesh_ibug68.h"

namespace headcast {

// Index i holds the mesh point for iBUG landmark i+1. "Right" is the subject's right
// (image left in a frontal view), as in iBUG.
const std::array<int, 68> kMeshToIbug68 = {
    // 1-17 jaw, from the subject's right ear via the chin (9 = 152) to the left ear
    127, 234, 93, 132, 58, 172, 136, 150, 152, 377, 365, 397, 288, 361, 323, 454, 356,
    // 18-22 right brow (outer to inner), 23-27 left brow (inner to outer)
    70, 63, 105, 66, 107, 336, 296, 334, 293, 300,
    // 28-31 nose ridge (top to tip), 32-36 nose base (right to left)
    168, 197, 5, 4, 75, 97, 2, 326, 305,
    // 37-42 right eye (outer corner, upper lid, inner corner, lower lid)
    33, 160, 158, 133, 153, 144,
    // 43-48 left eye (inner corner, upper lid, outer corner, lower lid)
    362, 385, 387, 263, 373, 380,
    // 49-60 outer lips (right corner, upper, left corner, lower)
    61, 39, 37, 0, 267, 269, 291, 405, 314, 17, 84, 181,
    // 61-68 inner lips (right corner, upper, left corner, lower)
    78, 82, 13, 312, 308, 317, 14, 87};

}  // namespace headcast
