#pragma once
// Synthetic texturing scenes shared by the texture tests: a head that is not in the
// database, a procedural ground-truth face texture with detail (freckles, pores), and
// lit renders of it from given head rotations with exact landmarks, plus the cameras
// that PnP (landmark_targets) estimates from those landmarks for a given mesh.
#include <string>
#include <vector>

#include "core/model/face_model.h"
#include "core/texture/texture_types.h"

namespace headcast::test {

const FaceModel& ict_model();

// The ground truth texture: a different skin tone and seed than the average texture,
// with 3000 freckles so that misregistration shows in SSIM.
SkinRecipe ground_truth_recipe();

struct SyntheticHead {
  std::vector<float> truth;  // the head's vertices (seed 4242: not in the database)
  cv::Mat texture;           // its ground-truth face tile
};
SyntheticHead synthetic_head(int texture_size);

// The exact projections of the model's 68 landmark vertices of `vertices` through `camera`.
Landmarks2d exact_landmarks(const FaceModel& model, const std::vector<float>& vertices,
                            const Camera& camera);

// Lit renders (paper's five lights, 640x480, 40 degree field of view, 55 cm) of the head
// with its texture, one per rotation; landmarks are the exact projections. The cameras
// are estimated for `mesh` by landmark_targets, as the product does (yaw from PnP too).
std::vector<TextureView> render_views(const SyntheticHead& head, const std::vector<HeadRotation>& rotations,
                                      const std::vector<float>& mesh);

}  // namespace headcast::test
