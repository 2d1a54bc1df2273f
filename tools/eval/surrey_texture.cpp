#include "tools/eval/surrey_texture.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "tools/eval/photo_faces.h"
#include "tools/eval/surrey_model.h"

namespace headcast::eval {
namespace {

// Bilinear sample at a corner-origin pixel position; false outside the image.
bool sample(const cv::Mat& img, double x, double y, cv::Vec3f& out) {
  const double px = x - 0.5, py = y - 0.5;
  if (px < 0 || py < 0 || px >= img.cols - 1 || py >= img.rows - 1) return false;
  const int x0 = int(px), y0 = int(py);
  const float fx = float(px - x0), fy = float(py - y0);
  const cv::Vec3b &a = img.at<cv::Vec3b>(y0, x0), &b = img.at<cv::Vec3b>(y0, x0 + 1),
                  &c = img.at<cv::Vec3b>(y0 + 1, x0), &d = img.at<cv::Vec3b>(y0 + 1, x0 + 1);
  for (int ch = 0; ch < 3; ++ch)
    out[ch] = (1 - fx) * (1 - fy) * a[ch] + fx * (1 - fy) * b[ch] + (1 - fx) * fy * c[ch] +
              fx * fy * d[ch];
  return true;
}

float sample_mask(const cv::Mat& m, double x, double y) {
  const int xi = int(std::floor(x)), yi = int(std::floor(y));
  if (xi < 0 || yi < 0 || xi >= m.cols || yi >= m.rows) return 0.f;
  return m.at<float>(yi, xi);
}

cv::Vec3b median_colour(const cv::Mat& img, const cv::Mat& mask) {
  std::vector<uchar> ch[3];
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (mask.at<uchar>(y, x))
        for (int c = 0; c < 3; ++c) ch[c].push_back(img.at<cv::Vec3b>(y, x)[c]);
  if (ch[0].empty()) throw Error("surrey texture: the photo's face region is empty");
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    std::nth_element(ch[c].begin(), ch[c].begin() + ch[c].size() / 2, ch[c].end());
    out[c] = ch[c][ch[c].size() / 2];
  }
  return out;
}

}  // namespace

cv::Mat photo_face_mask(cv::Size size, const Landmarks2d& lm, float forehead_extent) {
  cv::Point2f brows(0, 0);
  for (int i = 17; i < 27; ++i) brows += lm[i] * 0.1f;
  const cv::Point2f up = (brows - lm[8]) * forehead_extent;
  std::vector<cv::Point> pts, hull;
  for (int i = 0; i < 68; ++i) pts.emplace_back(cvRound(lm[i].x), cvRound(lm[i].y));
  for (int i = 17; i < 27; ++i) pts.emplace_back(cvRound(lm[i].x + up.x), cvRound(lm[i].y + up.y));
  cv::convexHull(pts, hull);
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  return mask;
}

SurreyTexture bake_surrey_texture(const SurreyModel& model, const std::vector<float>& x,
                                  const PhotoFace& photo, int size) {
  if (x.size() != size_t(SurreyModel::kNumVertices) * 3)
    throw Error("surrey texture: the head has " + std::to_string(x.size() / 3) +
                " vertices, not 3448");
  if (size < 64) throw Error("surrey texture: the texture size must be at least 64");
  SurreyTexture out;
  // Pose of this head in the photo, from the fixed landmark vertices.
  std::vector<cv::Point2f> image_points;
  std::vector<Eigen::Vector3d> model_points;
  for (int i = 0; i < 68; ++i) {
    const int v = model.landmark_vertices()[i];
    if (v < 0) continue;
    image_points.push_back(photo.landmarks[i]);
    model_points.emplace_back(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
  }
  const PoseIntrinsics k = PoseIntrinsics::for_image(photo.image.size());
  out.photo_pose = solve_head_pose(image_points, model_points, k);
  const Eigen::Matrix3d R = out.photo_pose.camera_from_model;
  const Eigen::Vector3d t = out.photo_pose.translation_cm;

  // The face region, shrunk a little (the hull's edge is the jaw outline, beyond which is
  // neck or background) and feathered.
  const cv::Mat hull = photo_face_mask(photo.image.size(), photo.landmarks);
  out.skin = median_colour(photo.image, hull);
  const double face_px = cv::norm(photo.landmarks[8] - photo.landmarks[27]);
  cv::Mat shrunk, mask;
  const int r = std::max(1, int(0.04 * face_px));
  cv::erode(hull, shrunk,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  shrunk.convertTo(mask, CV_32F, 1.0 / 255);
  cv::GaussianBlur(mask, mask, cv::Size(), 0.04 * face_px);

  cv::Mat colour(size, size, CV_32FC3, cv::Scalar::all(0)),
      weight(size, size, CV_32F, cv::Scalar(0));
  const std::vector<float>& uv = model.uv_eos();
  const std::vector<int32_t>& tri = model.triangles();
  for (int f = 0; f < SurreyModel::kNumTriangles; ++f) {
    const int* idx = tri.data() + 3 * f;
    Eigen::Vector3d P[3];
    double U[3], V[3];
    for (int j = 0; j < 3; ++j) {
      P[j] = R * Eigen::Vector3d(x[3 * idx[j]], x[3 * idx[j] + 1], x[3 * idx[j] + 2]) + t;
      U[j] = uv[2 * idx[j]] * size;
      V[j] = uv[2 * idx[j] + 1] * size;
    }
    // CCW triangles: the outward normal; how squarely the photo's camera sees the triangle.
    const Eigen::Vector3d n = (P[1] - P[0]).cross(P[2] - P[0]).normalized();
    const double facing = -n.dot(((P[0] + P[1] + P[2]) / 3).normalized());
    const float w_facing = float(std::clamp((facing - 0.15) / 0.35, 0.0, 1.0));
    const double area = (U[1] - U[0]) * (V[2] - V[0]) - (U[2] - U[0]) * (V[1] - V[0]);
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({U[0], U[1], U[2]}))));
    const int x1 = std::min(size - 1, int(std::ceil(std::max({U[0], U[1], U[2]}))));
    const int y0 = std::max(0, int(std::floor(std::min({V[0], V[1], V[2]}))));
    const int y1 = std::min(size - 1, int(std::ceil(std::max({V[0], V[1], V[2]}))));
    for (int ty = y0; ty <= y1; ++ty)
      for (int tx = x0; tx <= x1; ++tx) {
        const double px = tx + 0.5, py = ty + 0.5;
        const double b1 = ((px - U[0]) * (V[2] - V[0]) - (U[2] - U[0]) * (py - V[0])) / area;
        const double b2 = ((U[1] - U[0]) * (py - V[0]) - (px - U[0]) * (V[1] - V[0])) / area;
        const double b0 = 1 - b1 - b2;
        if (b0 < -1e-9 || b1 < -1e-9 || b2 < -1e-9) continue;
        const Eigen::Vector3d c = b0 * P[0] + b1 * P[1] + b2 * P[2];
        const double ix = k.fx * c.x() / c.z() + k.cx, iy = k.fy * c.y() / c.z() + k.cy;
        cv::Vec3f s;
        if (!sample(photo.image, ix, iy, s)) s = cv::Vec3f(out.skin[0], out.skin[1], out.skin[2]);
        colour.at<cv::Vec3f>(ty, tx) = s;
        weight.at<float>(ty, tx) = w_facing * sample_mask(mask, ix, iy);
      }
  }
  // Feather the weight in UV space too, so that the facing ramp has no triangle edges.
  cv::GaussianBlur(weight, weight, cv::Size(), size / 200.0);
  out.bgr.create(size, size, CV_8UC3);
  const cv::Vec3f skin(out.skin[0], out.skin[1], out.skin[2]);
  for (int ty = 0; ty < size; ++ty)
    for (int tx = 0; tx < size; ++tx) {
      const float w = weight.at<float>(ty, tx);
      const cv::Vec3f c = w * colour.at<cv::Vec3f>(ty, tx) + (1 - w) * skin;
      out.bgr.at<cv::Vec3b>(ty, tx) =
          cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                    cv::saturate_cast<uchar>(c[2]));
    }
  return out;
}

}  // namespace headcast::eval
