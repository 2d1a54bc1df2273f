#include "core/landmarks/face_mesh.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/common/paths.h"
#include "core/landmarks/blazeface.h"
#include "core/landmarks/onnx_net.h"

namespace headcast {
namespace {

// MediaPipe's face_detection_front_detection_to_roi and face_landmark_landmarks_to_roi
// both enlarge the face's box by 1.5 and make it square.
constexpr float kRoiScale = 1.5f;

}  // namespace

FaceMeshNetwork::FaceMeshNetwork(const std::string& model_path)
    : net_(
          load_onnx_net(model_path.empty() ? data_path("mediapipe/face_landmark.onnx") : model_path,
                        "face landmark")) {}

void FaceMeshNetwork::run_crop(const cv::Mat& bgr192, cv::Mat& points1404, float& presence_logit) {
  if (bgr192.size() != cv::Size(kInputSize, kInputSize) || bgr192.type() != CV_8UC3)
    throw Error("the face landmark network needs a 192x192 8-bit BGR input");
  // RGB in [0, 1].
  net_.setInput(cv::dnn::blobFromImage(bgr192, 1 / 255.0, {}, cv::Scalar(), true, false));
  std::vector<cv::Mat> outs;
  net_.forward(outs, std::vector<std::string>{"conv2d_21", "conv2d_31"});
  points1404 = outs[0].reshape(1, 1).clone();
  presence_logit = outs[1].ptr<float>()[0];
}

FaceMesh FaceMeshNetwork::run(const cv::Mat& bgr, const FaceRoi& roi) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw Error("the face landmark network needs an 8-bit BGR image");
  if (!(roi.size >= 1)) throw Error("face landmark ROI must be at least 1 pixel");
  cv::Mat raw;
  float logit = 0;
  run_crop(roi.crop(bgr, kInputSize), raw, logit);
  FaceMesh mesh;
  mesh.roi = roi;
  mesh.presence = 1 / (1 + std::exp(-std::clamp(logit, -100.f, 100.f)));
  const cv::Matx23d m = roi.crop_to_image(kInputSize);
  const float zscale = roi.size / kInputSize;
  const float* v = raw.ptr<float>();
  for (int i = 0; i < 468; ++i) {
    const double x = v[3 * i], y = v[3 * i + 1];
    mesh.points[i] = {float(m(0, 0) * x + m(0, 1) * y + m(0, 2)),
                      float(m(1, 0) * x + m(1, 1) * y + m(1, 2)), v[3 * i + 2] * zscale};
  }
  return mesh;
}

FaceRoi roi_from_detection(const FaceDetection& d) {
  FaceRoi r;
  r.centre = {d.box.x + d.box.width / 2, d.box.y + d.box.height / 2};
  r.size = kRoiScale * std::max(d.box.width, d.box.height);
  r.rotation = roll_from_eyes(d.keypoints[0], d.keypoints[1]);
  return r;
}

FaceRoi roi_from_mesh(const std::array<cv::Point3f, 468>& points) {
  const cv::Point2f right(points[kMeshRightEyeOuter].x, points[kMeshRightEyeOuter].y);
  const cv::Point2f left(points[kMeshLeftEyeOuter].x, points[kMeshLeftEyeOuter].y);
  const float rotation = roll_from_eyes(right, left);
  // Bounding box in the level frame: rotate the points by -rotation about their centroid.
  cv::Point2f c(0, 0);
  for (const auto& p : points) c += cv::Point2f(p.x, p.y);
  c /= 468.f;
  const float cs = std::cos(rotation), sn = std::sin(rotation);
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (const auto& p : points) {
    const float dx = p.x - c.x, dy = p.y - c.y;
    // Inverse of the crop's rotation (face_roi.cpp): u = c dx - s dy, v = s dx + c dy.
    const float u = cs * dx - sn * dy, v = sn * dx + cs * dy;
    x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
  }
  const float mu = (x0 + x1) / 2, mv = (y0 + y1) / 2;
  FaceRoi r;
  r.centre = {c.x + cs * mu + sn * mv, c.y - sn * mu + cs * mv};
  r.size = kRoiScale * std::max(x1 - x0, y1 - y0);
  r.rotation = rotation;
  return r;
}

}  // namespace headcast
