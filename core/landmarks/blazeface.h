#pragma once
// MediaPipe's BlazeFace short-range face detector (data/mediapipe/
// face_detection_short_range.onnx) run with OpenCV DNN: faces up to about 2 m from a
// phone or webcam, with six keypoints each. Decoding follows MediaPipe's
// face_detection_short_range graph: SSD anchors (strides 8, 16, 16, 16; fixed size),
// boxes and keypoints relative to their anchor in 128-pixel units, sigmoid scores above
// min_score, weighted non-maximum suppression at IoU 0.3.
//
// Not thread-safe (OpenCV's Net keeps its buffers): one instance per thread.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

namespace headcast {

struct FaceDetection {
  cv::Rect2f box;  // image pixels, corner-origin
  // Subject's right eye, left eye, nose tip, mouth centre, right ear tragion, left ear
  // tragion ("right" = the subject's right, which is image left in a frontal view).
  std::array<cv::Point2f, 6> keypoints;
  float score = 0;  // [0, 1]
};

class BlazeFace {
 public:
  static constexpr int kInputSize = 128;
  static constexpr int kAnchors = 896;
  // model_path empty: data_path("mediapipe/face_detection_short_range.onnx"). Throws Error
  // if the file is missing or not this network.
  explicit BlazeFace(const std::string& model_path = "");

  // Faces in an 8-bit BGR image, best score first. The image is padded to a square
  // (black) and scaled to 128x128, as MediaPipe does.
  std::vector<FaceDetection> detect(const cv::Mat& bgr, float min_score = 0.5f);

  // The raw network outputs for a 128x128 BGR input: 896x16 regressors, 896 logits.
  void run(const cv::Mat& bgr128, cv::Mat& regressors, cv::Mat& logits);

  // Anchor centres in [0, 1] of the 128x128 input, in the network's output order.
  static const std::vector<cv::Point2f>& anchors();

 private:
  cv::dnn::Net net_;
};

}  // namespace headcast
