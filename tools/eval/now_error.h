#pragma once
// NoW-benchmark-style shape error of a reconstructed head against a ground-truth scan.
//
// Protocol (Sanyal, Bolkart, Feng, Black, "Learning to Regress 3D Face Shape and
// Expression from an Image without 3D Supervision", CVPR 2019; official code
// github.com/soubhiksanyal/now_evaluation, scan2mesh_computations.py):
//  1. The scan is cropped to the face: points within a sphere around a centre between
//     nose and eyes (now_face_crop below, NoW's compute_mask/crop_face_scan).
//  2. The predicted mesh is aligned to the scan by the similarity (scale, rotation,
//     translation) that best maps its 7 landmarks onto the scan's (Umeyama 1991; NoW
//     uses Procrustes with the same least-squares objective).
//  3. Starting there, the alignment is refined on the scan-to-mesh distance (ICP; rotation
//     and translation, the scale staying at the landmark estimate): each iteration finds
//     every scan point's exact closest surface point (point-to-triangle,
//     tools/eval/closest_point.h) and moves the mesh by a Gauss-Newton step on those
//     distances (point-to-plane), kept only if it lowers their sum of squares; otherwise
//     by the Kabsch step on the same pairs, which cannot raise it. So every iteration goes
//     downhill on the objective NoW minimises (with dogleg), from the same start. It stops
//     when the mean distance moves less than convergence_mm or after max_icp_iterations.
//     No pairs are rejected: NoW keeps every cropped scan point, and a rejection threshold
//     would let a wrong reconstruction hide its worst region.
//  4. The error is each cropped scan point's distance to the aligned predicted surface;
//     NoW reports its median, mean and standard deviation in millimetres.
//
// Differences from the official code, all deliberate:
//  - NoW's refinement also frees the scale (s, r, t in rigid_scan_2_mesh_alignment, with
//    only a penalty on negative s). Here the scale stays at the landmark estimate by
//    default, so ICP does not also shrink or grow a head of the wrong size onto the scan
//    (a head grown by 2 mm all round scores 2 mm so, about 0 with the scale free: see
//    NowErrorOffset in tests/tools/eval/now_error_test.cpp); NowOptions::refine_scale gives
//    NoW's behaviour.
//  - NoW's Procrustes allows a reflection ("best"); here the rotation is always proper.
//  - NoW's landmark annotations are made by hand on scan and mesh; here the caller
//    passes them (for the ICT head: now_landmark_points in tools/eval/now_ict.h).
//
// Cost: one tree build and about 5-10 iterations; an ICT skin (34k triangles) against 10k
// scan points takes about 0.15 s at -O3 (the late iterations reuse each point's short
// list of candidate triangles, exactly: ClosestPointTree::closest with a margin).
#include <array>
#include <vector>

#include <Eigen/Core>

#include "tools/eval/closest_point.h"

namespace headcast::eval {

// NoW's 7 landmarks as 1-based iBUG-68 numbers, in NoW's order: outer and inner corner
// of the subject's right eye, inner and outer corner of the left eye, nose tip, right
// and left mouth corner. The crop relies on the order: [0]/[3] outer eye corners,
// [1]/[2] inner eye corners, [4] the nose point. (NoW's code calls [4] "nose-bottom";
// iBUG 31 is the tip of the nose, 34 its base. The crop and the initial alignment are
// what it feeds, and ICP makes the final error insensitive to it.)
constexpr std::array<int, 7> kNowLandmarkIbug = {37, 40, 43, 46, 31, 49, 55};

struct NowOptions {
  int max_icp_iterations = 30;   // 0: landmark similarity only
  double convergence_mm = 1e-4;  // stop once the mean distance moves less than this
  bool refine_scale = false;     // see "Differences" above
};

// x_scan = scale * rotation * x_predicted + translation.
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
};

struct NowShapeError {
  double median_mm = 0, mean_mm = 0, std_mm = 0;  // std: population (NumPy's np.std)
  int count = 0;                                  // scan points measured
  std::vector<double> distances_mm;               // per scan point, in input order
  Similarity predicted_to_scan;                   // final alignment
  Similarity landmark_alignment;                  // step 2 alone
  double landmark_mean_mm = 0;                    // mean distance after step 2 alone
  int icp_iterations = 0;                         // alignment updates made in step 3
  bool converged = false;                         // stopped by convergence_mm
};

// Steps 2-4. predicted: the reconstructed surface, only the triangles to measure against
// (e.g. the visible ICT skin), any unit that the landmark similarity maps to millimetres.
// predicted_landmarks and scan_landmarks: corresponding points (NoW: the 7 of
// kNowLandmarkIbug), at least 3 and not all on a line. scan_points: the cropped scan, mm.
// Throws headcast::Error on an empty scan, non-finite input, mismatched or degenerate
// landmarks, or an invalid mesh (validate_mesh).
NowShapeError now_shape_error(const TriangleMesh& predicted,
                              const std::vector<Eigen::Vector3d>& predicted_landmarks,
                              const std::vector<Eigen::Vector3d>& scan_points,
                              const std::vector<Eigen::Vector3d>& scan_landmarks,
                              const NowOptions& options = {});

// Step 1: NoW's face crop. With the 7 landmarks l in kNowLandmarkIbug order: centre
// c = l4 + 0.3 (m - l4) with m the midpoint of the inner eye corners, radius
// 1.4 * (|l0 - l3| + |m - l4|) / 2; keeps the points with |p - c| <= radius.
std::vector<Eigen::Vector3d> now_face_crop(const std::vector<Eigen::Vector3d>& scan_points,
                                           const std::vector<Eigen::Vector3d>& scan_landmarks);

// The least-squares similarity (with_scale) or rigid transform mapping from[i] onto to[i]
// (Umeyama 1991). Throws headcast::Error when there are fewer than 3 pairs, the counts
// differ, a point is not finite, or either set is collinear.
Similarity fit_similarity(const std::vector<Eigen::Vector3d>& from,
                          const std::vector<Eigen::Vector3d>& to, bool with_scale);

}  // namespace headcast::eval
