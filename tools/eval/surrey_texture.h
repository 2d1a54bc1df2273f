#pragma once
// A realistic texture for an SFM head (the SFM has no colour model): a real photo baked
// into the SFM's UV map. The SFM head is posed onto the photo's 68 landmarks by PnP (its
// 50 fixed landmark vertices), every texel's 3D point is projected into the photo and
// the photo is sampled there. Texels the photo does not show well (turned away from its
// camera, or outside the face: hair, ears, background) fade to the photo's median skin
// colour.
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"
#include "core/regions/face_regions.h"

namespace headcast::eval {

class SurreyModel;
struct PhotoFace;

struct SurreyTexture {
  cv::Mat bgr;          // size x size, eos UV convention: texel (x, y) <-> (u, v) = (x, y) / size
  cv::Vec3b skin;       // the photo's median skin colour (BGR)
  HeadPose photo_pose;  // the head's pose in the photo
};

// vertices_cm: the SFM head (surrey_to_model_cm). Throws Error for a wrong vertex count
// or size < 64.
SurreyTexture bake_surrey_texture(const SurreyModel& model, const std::vector<float>& vertices_cm,
                                  const PhotoFace& photo, int size = 512);

// The face region of a photo: the hull of the 68 landmarks with the brows pushed up the
// forehead by forehead_extent of the brows-to-chin distance, 255 inside (CV_8U).
cv::Mat photo_face_mask(cv::Size size, const Landmarks2d& landmarks, float forehead_extent = 0.3f);

}  // namespace headcast::eval
