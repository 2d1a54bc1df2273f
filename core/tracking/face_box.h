#pragma once
// Where the face detector WOULD put its box, predicted from a frame's 68 points and pose,
// so that tracking can hand the shape predictor the kind of box it was trained on.
//
// The detector's box is not the landmarks' bounding box: on dlib's example photos it is
// 1.09x the points' height and its centre sits 6% of its width above their mean (and on
// a turned head the jaw contour shifts the bounding box, but not the detector's box).
// Handing the predictor the bare bounding box shrinks the fit a little each frame: on a
// render at yaw 20 the box collapsed to nothing within 23 frames; with this model it stays
// within 2% of the detector's box and the points' error stays the detection's (measured
// by iterating box -> fit -> box on renders at yaw -40..40, pitch +-5).
//
//   width  = scale_cm * fx / z     (z: the depth of the model's landmark centroid)
//   centre = mean of the 68 points + (offset_x, offset_y) * width
//
// fx / z is the pixels per centimetre at the face, which does not change as the head
// turns or tilts (the points' extent does). scale_cm is the subject's face size as the
// detector frames it; it and the offsets are re-learned from every detection.
#include <array>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/landmarks/detector_box.h"  // landmark_mean, iou
#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"

namespace headcast {

struct FaceBoxParams {
  // Defaults measured on the 61 faces dlib finds in its example photos with the ICT
  // neutral as the pose model (15.0 on ICT renders): detector box / (fx/z) = 16.0 cm,
  // (box centre - point mean) / width = (-0.01, -0.06).
  double scale_cm = 16.0;
  double offset_x = -0.01, offset_y = -0.06;
  double learning_rate = 0.3;  // weight of each new detection in the running calibration
};

class FaceBoxModel {
 public:
  FaceBoxModel(const LandmarkModelPoints& model, const FaceBoxParams& params = {});

  // The predicted detector box for these points and their pose (fx: focal length, px).
  // Without a pose (null: the solver failed) the points' extent gives the size.
  cv::Rect2f box(const std::array<cv::Point2f, 68>& points, const HeadPose* pose, double fx) const;
  // Learns from a detection: its box, its fitted points and their pose.
  void calibrate(const cv::Rect2f& detector_box, const std::array<cv::Point2f, 68>& points,
                 const HeadPose& pose, double fx);
  void reset();
  const FaceBoxParams& current() const { return current_; }

 private:
  double pixels_per_cm(const HeadPose& pose, double fx) const;

  Eigen::Vector3d centroid_;  // of the model's 68 landmark points
  FaceBoxParams defaults_, current_;
};

}  // namespace headcast
