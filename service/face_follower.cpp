#include "service/face_follower.h"

#include "core/common/error.h"

namespace headcast::service {

FollowedFace FaceFollower::track(const cv::Mat& bgr) {
  FollowedFace out;
  const std::vector<FaceLandmarks> faces = detector_->detect(bgr);
  if (faces.empty()) return out;
  out.landmarks = faces.front();  // largest first
  try {
    out.pose = estimate_head_pose(out.landmarks.points, model_, PoseIntrinsics::for_image(bgr.size()));
  } catch (const Error&) {
    // Points no pose can explain (a face-like pattern on a wall): treat as no face.
    return out;
  }
  out.found = true;
  return out;
}

}  // namespace headcast::service
