"""Derives the contour points of the 468 -> 68 iBUG table (core/landmarks/mesh_ibug68.cpp)
from MediaPipe's canonical face geometry alone, so the table is not fitted to any test
image.

iBUG spaces the points of a contour (jaw, nose ridge, lips) evenly along it between fixed
ends. So for each contour: walk MediaPipe's own contour (its FACEMESH_FACE_OVAL and
FACEMESH_LIPS connection chains, and the nose ridge) in the canonical mesh seen frontally
(x, y), and take the mesh vertex nearest to each evenly spaced arc length. The brows, the
eyes' corners and lids, the nose base and the contours' ends are single named vertices,
listed in mesh_ibug68.cpp directly.

Usage: derive_ibug68.py data/mediapipe/canonical_face.obj
"""
import sys

import numpy as np

# MediaPipe's chains, in the direction iBUG numbers the points.
JAW_RIGHT = [127, 234, 93, 132, 58, 172, 136, 150, 149, 176, 148, 152]  # iBUG 1 -> 9
JAW_LEFT = [152, 377, 400, 378, 379, 365, 397, 288, 361, 323, 454, 356]  # iBUG 9 -> 17
NOSE_RIDGE = [168, 6, 197, 195, 5, 4]                                    # iBUG 28 -> 31
OUTER_UPPER = [61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291]          # iBUG 49 -> 55
OUTER_LOWER = [291, 375, 321, 405, 314, 17, 84, 181, 91, 146, 61]        # iBUG 55 -> 49
INNER_UPPER = [78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308]         # iBUG 61 -> 65
INNER_LOWER = [308, 324, 318, 402, 317, 14, 87, 178, 88, 95, 78]         # iBUG 65 -> 61


def vertices(path):
    v = [list(map(float, l.split()[1:4])) for l in open(path) if l.startswith("v ")]
    return np.array(v)[:, :2]


def spaced(chain, xy, n_intervals):
    """The chain's vertices nearest (in arc length) to n_intervals + 1 evenly spaced points,
    ends included."""
    p = xy[chain]
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    return [chain[int(np.argmin(np.abs(s - t)))] for t in np.linspace(0, s[-1], n_intervals + 1)]


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    xy = vertices(argv[1])
    jaw = spaced(JAW_RIGHT, xy, 8) + spaced(JAW_LEFT, xy, 8)[1:]
    print("jaw 1-17:       ", jaw)
    print("nose 28-31:     ", spaced(NOSE_RIDGE, xy, 3))
    print("outer 49-55:    ", spaced(OUTER_UPPER, xy, 6))
    print("outer 55-49:    ", spaced(OUTER_LOWER, xy, 6), "(56-60 are the inner five)")
    print("inner 61-65:    ", spaced(INNER_UPPER, xy, 4))
    print("inner 65-61:    ", spaced(INNER_LOWER, xy, 4), "(66-68 are the inner three)")


if __name__ == "__main__":
    main(sys.argv)
