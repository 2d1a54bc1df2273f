#pragma once
// MediaPipe's 468-point face landmark network (data/mediapipe/face_landmark.onnx) run with
// OpenCV DNN on a rotated square region of interest (face_roi.h).
//
// Not thread-safe (OpenCV's Net keeps its buffers): one instance per thread.
#include <array>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "core/landmarks/face_roi.h"

namespace headcast {

struct FaceDetection;

struct FaceMesh {
  // x, y: image pixels (corner-origin); z: depth relative to the face's centre at the scale
  // of x (image pixels), larger = further from the camera.
  std::array<cv::Point3f, 468> points;
  float presence = 0;  // probability that the ROI holds a face, [0, 1]
  FaceRoi roi;         // the ROI the points were found in
};

// MediaPipe's landmark indices used below.
constexpr int kMeshRightEyeOuter = 33;  // subject's right eye, outer corner (image left)
constexpr int kMeshLeftEyeOuter = 263;

class FaceMeshNetwork {
 public:
  static constexpr int kInputSize = 192;
  // model_path empty: data_path("mediapipe/face_landmark.onnx"). Throws Error if the file
  // is missing or not this network.
  explicit FaceMeshNetwork(const std::string& model_path = "");

  // The 468 points in an ROI of an 8-bit BGR image.
  FaceMesh run(const cv::Mat& bgr, const FaceRoi& roi);
  // The raw outputs for a 192x192 BGR input: 1404 values (x, y, z in input pixels), the
  // face-presence logit.
  void run_crop(const cv::Mat& bgr192, cv::Mat& points1404, float& presence_logit);

 private:
  cv::dnn::Net net_;
};

// MediaPipe's ROI for the landmark network from a BlazeFace detection: the box's centre,
// 1.5 times its larger side, rotated so that the eye keypoints are level.
FaceRoi roi_from_detection(const FaceDetection& d);
// MediaPipe's ROI for the next frame from this frame's points: the bounding box of the 468
// points in the frame rotated level by the outer eye corners, 1.5 times its larger side.
FaceRoi roi_from_mesh(const std::array<cv::Point3f, 468>& points);

}  // namespace headcast
