#pragma once
// One view of a face, from selection to reconstruction: the frame, its landmarks and its
// camera (the intrinsics, and the head's pose seen through them). The tracker's selected
// frames (SelectedFrame), the avatar's slots (AvatarSlots), the CLI's photos and the
// shape methods' input are all this type; the texture stage sees each view through the
// camera of the reconstructed head instead (core/texture/texture_types.h, TextureView,
// made from a FaceView by the avatar builder).
#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"

namespace headcast {

struct FaceView {
  cv::Mat image;              // 8-bit BGR (or grey), the full frame
  FaceLandmarks landmarks;    // the detection: its 68 points, box, confidence, dense mesh
  HeadPose pose;              // against the neutral head, through `intrinsics`
  PoseIntrinsics intrinsics;  // the camera's; PoseIntrinsics::for_image when not known

  // A view of `image` with only its 68 points known (fits, tests, evaluations).
  static FaceView of_points(cv::Mat image, const Landmarks2d& points,
                            const PoseIntrinsics& intrinsics) {
    FaceView v;
    v.image = std::move(image);
    v.landmarks.points = points;
    v.intrinsics = intrinsics;
    return v;
  }
};

}  // namespace headcast
