#pragma once
// Where a reconstructed head sits in each photo: the camera that the texture stage and the
// photometric identity fit sample the photo through.
#include <vector>

#include "core/landmarks/face_view.h"
#include "core/landmarks/head_pose.h"
#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

// The view through the camera that maps `vertices_cm` (a head in the model's frame) onto
// the view's landmarks, found by PnP through the view's intrinsics: on the landmarker's 468
// dense points where the view has them (their places on this head by
// data/mediapipe/ict_correspondence.txt, estimate_head_pose_dense), else on the 68.
// guess: a pose near the answer (the landmark fit's of this view) that starts the 68-point
// solve instead of its two blind seeds (EPnP and a frontal guess); they still run if it fails.
TextureView texture_view(const FaceView& view, const std::vector<float>& vertices_cm,
                         const FaceModel& model, const HeadPose* guess = nullptr);

}  // namespace headcast
