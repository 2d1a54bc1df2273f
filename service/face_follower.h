#pragma once
// The daemon's per-frame face finding: landmarks and head pose of the most prominent
// face. An interim stand-in with the interface of core/tracking's FaceTracker (track()
// -> found, landmarks, pose), which replaces it once it is in the tree; until then every
// frame runs the detector (~20 ms at 640x480), which is what the pipeline was sized for.
#include <memory>

#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"

namespace headcast::service {

struct FollowedFace {
  bool found = false;
  FaceLandmarks landmarks;
  HeadPose pose;
};

class FaceFollower {
 public:
  FaceFollower(std::unique_ptr<LandmarkDetector> detector, const LandmarkModelPoints& model)
      : detector_(std::move(detector)), model_(model) {}

  FollowedFace track(const cv::Mat& bgr);

 private:
  std::unique_ptr<LandmarkDetector> detector_;
  LandmarkModelPoints model_;
};

}  // namespace headcast::service
