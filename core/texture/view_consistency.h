#pragma once
// Does a side view show the same person as the frontal view? The landmarks alone cannot
// tell (dlib's 68 points are a few pixels off, and people's landmark layouts differ by
// about as much), so we compare what the two photos show at the same places of the head
// reconstructed from the frontal view:
//
//   * the surface points: face vertices that both views see (in front of the view's
//     z-buffer of the mesh, facing the camera by at least min_cos, inside the hull of
//     the view's landmarks and clear of the mesh's silhouette, off the eyes, whose gaze
//     and lids differ between shots, and off saturated pixels, which have lost their colour);
//   * each image, blurred in proportion to the face's size (the landmarks, and so the
//     cameras, are a few pixels off), sampled at each point's projection;
//   * skin colour: the distance between the two views' median chromaticities
//     (r, g) = (R, G) / (R + G + B), which exposure (a gain on all channels) and shading
//     leave as they are;
//   * colour pattern: the normalised cross-correlation (NCC) of the chromaticities over
//     the points (lips, brows, flushed cheeks, blemishes against the rest of the skin);
//   * grey pattern: the NCC of the grey values after dividing out each view's shading,
//     fitted by second-order spherical harmonics of the camera-frame normals.
//
//   score = chroma_distance / chroma_scale - chroma_ncc - albedo_ncc
//
// Larger is less alike. The threshold and the measured distributions (same person under
// other lights, exposure +-30%, yaw 25-35, pitch +-5; other people) are in docs/TEXTURE.md,
// "Views of different people".
#include <vector>

#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

struct ViewConsistencyParams {
  float min_cos = 0.4f;             // both views see the point at least this frontally
  float blur_eye_fraction = 0.04f;  // Gaussian sigma: this fraction of the view's eye distance
                                    // (0.08 separated worse: docs/TEXTURE.md)
  // Fewer common points than this: no verdict (same_person stays true). A 30 degree view
  // of a 640x480 head shares ~1300-2000 with the frontal view; saturated skin can take
  // most of them away, and then the statistics are too weak to accuse anyone.
  int min_points = 600;
  // A view whose r chromaticity varies less than this over the points is grey: only the
  // chroma distance is compared (chroma_ncc = albedo_ncc = 1).
  double min_chroma_sd = 0.002;
  double chroma_scale = 10;  // chroma_distance units worth one unit of correlation
  // Above: another person. Measured (docs/TEXTURE.md): the same person -1.83..-0.39 (133
  // views), other people -0.42..7.4 (107 of 112 above this).
  double max_score = -0.1;
};

struct ViewConsistency {
  int points = 0;              // surface points both views see well
  double chroma_distance = 0;  // |median (r, g) of one view - the other's| x 1000
  double chroma_sd = 0;        // the smaller of the views' standard deviations of r
  double chroma_ncc = 0;       // mean NCC of r and of g between the views (1 if a view is grey)
  double albedo_ncc = 0;       // NCC of the shading-free grey values (1 if a view is grey)
  double score = 0;            // see above (0 when points < min_points)
  bool same_person = true;     // score <= max_score, or too few points to tell
};

// reference, other: the two views with the cameras that see `mesh_vertices_cm` (the head
// reconstructed from the reference view) as they show the face (landmark_targets()).
// Throws Error if the mesh has the wrong size or an image is not 8-bit BGR.
ViewConsistency compare_views(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                              const TextureView& reference, const TextureView& other,
                              const ViewConsistencyParams& params = {});

}  // namespace headcast
