#include "core/texture/exposure_compensation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/rasterizer.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/image_band.h"
#include "core/texture/texture_evaluation.h"  // landmark_hull_mask

namespace headcast {
namespace {

// Where and what one view can be sampled: its blurred image, the region (landmark hull
// without the eyes, clear of the silhouette and of clipped pixels) and its z-buffer.
struct Sampler {
  cv::Mat blurred;  // CV_8UC3
  cv::Mat region;   // CV_8U
  cv::Mat depth;    // CV_32F
};

Sampler prepare(const TextureView& v, const MeshView& mesh, const ExposureParams& p) {
  Sampler s;
  const double eye = cv::norm(v.landmarks[36] - v.landmarks[45]);
  const int k = std::max(3, 2 * cvRound(0.5 * p.blur_eye_fraction * eye) + 1);
  // Only the region's pixels are sampled, and it lies in the landmarks' box: the images
  // below are made in that box grown beyond the erosions' reach (k px), the same values
  // there as on the whole image (the blur reads the pixels around the box) in a fraction
  // of the time.
  const cv::Rect box = landmark_window(v.image.size(), v.landmarks, k + 4);
  s.blurred = cv::Mat::zeros(v.image.size(), CV_8UC3);
  if (!box.empty()) cv::blur(v.image(box), s.blurred(box), cv::Size(k, k));
  s.region = landmark_hull_mask(v.image.size(), v.landmarks);
  // The eyes: gaze, lids and catch lights differ from shot to shot.
  for (int first : {36, 42}) {
    std::vector<cv::Point> lid;
    for (int i = first; i < first + 6; ++i)
      lid.emplace_back(cvRound(v.landmarks[i].x), cvRound(v.landmarks[i].y));
    cv::fillConvexPoly(s.region, lid, cv::Scalar(0));
    cv::polylines(s.region, std::vector<std::vector<cv::Point>>{lid}, true, cv::Scalar(0),
                  std::max(1, cvRound(0.2 * eye)));
  }
  // Clipped pixels have lost their ratio (a gain cannot be read off a 255); grown by the blur.
  cv::Mat clipped = cv::Mat::zeros(v.image.size(), CV_8U);
  render_depth(mesh, v.camera, box, s.depth);
  if (!box.empty()) {
    cv::Mat unclipped;
    cv::inRange(v.image(box), cv::Scalar(0, 0, 0), cv::Scalar(249, 249, 249), unclipped);
    cv::erode(unclipped, clipped(box), cv::Mat(), cv::Point(-1, -1), k / 2 + 1);
  }
  s.region &= clipped;
  s.region &= inside_silhouette(s.depth, box, cv::Mat(), k);  // the blur must not reach background
  return s;
}

// The blurred colour at the vertex's projection where the view sees it well, else false.
bool sample(const TextureView& v, const Sampler& s, const Eigen::Vector3d& x,
            const Eigen::Vector3d& n, float min_cos, cv::Vec3f& out) {
  const Eigen::Vector3d c = v.camera.to_camera(x);
  if (c.z() <= 0) return false;
  const Eigen::Vector2d px = v.camera.project(x);
  const int ix = static_cast<int>(std::floor(px.x())), iy = static_cast<int>(std::floor(px.y()));
  if (ix < 0 || iy < 0 || ix >= v.image.cols || iy >= v.image.rows) return false;
  if (!s.region.at<uint8_t>(iy, ix)) return false;
  if (c.z() > s.depth.at<float>(iy, ix) * 1.005f + 0.3f) return false;  // hidden
  if (-(v.camera.R * n).dot(c.normalized()) < min_cos) return false;
  const cv::Vec3b b = s.blurred.at<cv::Vec3b>(iy, ix);
  if (std::min({b[0], b[1], b[2]}) < 4) return false;  // too dark for a ratio
  out = cv::Vec3f(b[0], b[1], b[2]);
  return true;
}

double median(std::vector<double>& v) {
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace

ViewGains solve_view_gains(const FaceModel& model, const std::vector<float>& x,
                           const std::vector<TextureView>& views, size_t reference,
                           const ExposureParams& p) {
  check_views_with_cameras(model, x, views, reference, "exposure");
  const int K = static_cast<int>(views.size());
  ViewGains out;
  out.reference = reference;
  out.gain.assign(K, cv::Vec3f(1, 1, 1));
  out.shared_points.assign(K, 0);
  if (K < 2) return out;

  const std::vector<int32_t> triangles = visible_triangles(model);
  const MeshView mesh{x.data(),         model.num_vertices(),
                      triangles.data(), static_cast<int>(triangles.size() / 3),
                      nullptr,          nullptr};
  const std::vector<float> normals = vertex_normals(mesh);
  std::vector<Sampler> samplers;
  for (const TextureView& v : views) samplers.push_back(prepare(v, mesh, p));

  // Per face vertex, the log colour in every view that sees it (NaN: not seen).
  const GeometryRange& face = model.geometries()[kFace];
  const int V = face.v_last - face.v_first + 1;
  std::vector<cv::Vec3f> logc(static_cast<size_t>(V) * K);
  std::vector<uint8_t> seen(static_cast<size_t>(V) * K, 0);
  for (int i = 0; i < V; ++i) {
    const int v = face.v_first + i;
    const Eigen::Vector3d pos(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
    const Eigen::Vector3d n(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
    for (int k = 0; k < K; ++k) {
      cv::Vec3f c;
      if (!sample(views[k], samplers[k], pos, n, p.min_cos, c)) continue;
      seen[size_t(i) * K + k] = 1;
      for (int ch = 0; ch < 3; ++ch) logc[size_t(i) * K + k][ch] = std::log(c[ch]);
    }
  }

  // One equation per pair with enough shared points; unknowns: every view but the reference.
  struct Pair {
    int a, b, n;
    double d[3];
  };
  std::vector<Pair> pairs;
  std::vector<double> diff[3];
  for (int a = 0; a < K; ++a)
    for (int b = a + 1; b < K; ++b) {
      for (auto& d : diff) d.clear();
      for (int i = 0; i < V; ++i)
        if (seen[size_t(i) * K + a] && seen[size_t(i) * K + b])
          for (int ch = 0; ch < 3; ++ch)
            diff[ch].push_back(logc[size_t(i) * K + a][ch] - logc[size_t(i) * K + b][ch]);
      const int n = static_cast<int>(diff[0].size());
      if (n < p.min_points) continue;
      Pair pr{a, b, n, {median(diff[0]), median(diff[1]), median(diff[2])}};
      pairs.push_back(pr);
      out.shared_points[a] += n;
      out.shared_points[b] += n;
    }
  if (pairs.empty()) return out;
  std::vector<int> unknown(K, -1);
  int U = 0;
  for (int k = 0; k < K; ++k)
    if (k != static_cast<int>(reference)) unknown[k] = U++;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<int>(pairs.size()), U);
  Eigen::MatrixXd B(static_cast<int>(pairs.size()), 3);
  for (size_t r = 0; r < pairs.size(); ++r) {
    const Pair& pr = pairs[r];
    const double w = std::sqrt(static_cast<double>(pr.n));
    if (unknown[pr.a] >= 0) A(r, unknown[pr.a]) = w;
    if (unknown[pr.b] >= 0) A(r, unknown[pr.b]) = -w;
    for (int ch = 0; ch < 3; ++ch) B(r, ch) = -w * pr.d[ch];
  }
  // A view that shares no pair with the others has an all-zero column: the small ridge
  // keeps the system solvable and leaves that view's log gain at 0 (gain 1).
  const Eigen::MatrixXd normal = A.transpose() * A + 1e-9 * Eigen::MatrixXd::Identity(U, U);
  const Eigen::MatrixXd l = normal.ldlt().solve(A.transpose() * B);
  const double lim = std::log(std::max(1.0f, p.max_gain));
  for (int k = 0; k < K; ++k) {
    if (unknown[k] < 0) continue;
    for (int ch = 0; ch < 3; ++ch)
      out.gain[k][ch] = static_cast<float>(std::exp(std::clamp(l(unknown[k], ch), -lim, lim)));
  }
  return out;
}

std::vector<TextureView> apply_view_gains(const std::vector<TextureView>& views,
                                          const ViewGains& gains) {
  std::vector<TextureView> out = views;
  for (size_t k = 0; k < out.size() && k < gains.gain.size(); ++k) {
    const cv::Vec3f g = gains.gain[k];
    if (g == cv::Vec3f(1, 1, 1)) continue;
    cv::Mat scaled;
    cv::multiply(views[k].image, cv::Scalar(g[0], g[1], g[2]), scaled, 1.0, CV_8UC3);
    out[k].image = scaled;
  }
  return out;
}

}  // namespace headcast
