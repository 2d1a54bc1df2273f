#include "core/texture/image_band.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"  // visible_surface_mask
#include "core/texture/depth_buffer.h"
#include "core/texture/texture_evaluation.h"  // landmark_hull_mask

namespace headcast {
namespace {

// Bilinear sample of m at band coordinates (x, y) (pixel centres at integers).
inline bool bilinear(const cv::Mat& m, double x, double y, float& out) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m.cols || y0 + 1 >= m.rows) return false;
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  out =
      (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

}  // namespace

bool ImageBand::sample(const Eigen::Vector2d& p, float& v) const {
  // Pixel centres sit at +0.5 in the view's coordinates.
  return bilinear(value, p.x() - 0.5 - origin.x(), p.y() - 0.5 - origin.y(), v);
}

bool ImageBand::sample(const Eigen::Vector2d& p, float& v, float& gx, float& gy) const {
  const double x = p.x() - 0.5 - origin.x(), y = p.y() - 0.5 - origin.y();
  return bilinear(value, x, y, v) && bilinear(dx, x, y, gx) && bilinear(dy, x, y, gy);
}

ImageBand band_pass(const TextureView& v, double detail_sigma, double shading_sigma) {
  std::vector<cv::Point2f> pts(v.landmarks.begin(), v.landmarks.end());
  const int margin = static_cast<int>(std::ceil(3 * shading_sigma)) + 4;
  const cv::Rect roi =
      (cv::boundingRect(pts) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
      cv::Rect(0, 0, v.image.cols, v.image.rows);
  cv::Mat grey, fine, coarse;
  cv::cvtColor(v.image(roi), grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(grey, CV_32F);
  cv::GaussianBlur(grey, fine, cv::Size(), detail_sigma);
  cv::GaussianBlur(grey, coarse, cv::Size(), shading_sigma);
  ImageBand b;
  b.origin = Eigen::Vector2d(roi.x, roi.y);
  b.value = fine - coarse;
  cv::Sobel(b.value, b.dx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(b.value, b.dy, CV_32F, 0, 1, 3, 1.0 / 8);
  return b;
}

ViewSupport ViewSupport::of(const TextureView& v, const MeshView& mesh) {
  ViewSupport s;
  s.region = landmark_hull_mask(v.image.size(), v.landmarks);
  // The region lies inside the landmarks' box, and the erosion below reaches 4 px: the
  // z-buffer is needed only in that box grown by a margin wider than the erosion, which
  // makes the result the same as on the whole image in a third of the time.
  constexpr int kErode = 4;
  const cv::Rect box = landmark_window(v.image.size(), v.landmarks, kErode + 4);
  render_depth(mesh, v.camera, box, s.depth);
  s.region &= inside_silhouette(s.depth, box, cv::Mat(), kErode);
  return s;
}

bool ViewSupport::sees(const TextureView& v, const Eigen::Vector3d& x, const Eigen::Vector3d& n,
                       float min_cos) const {
  const Eigen::Vector3d c = v.camera.to_camera(x);
  if (c.z() <= 0) return false;
  const Eigen::Vector2d px = v.camera.project(x);
  const int ix = static_cast<int>(std::floor(px.x())), iy = static_cast<int>(std::floor(px.y()));
  if (ix < 0 || iy < 0 || ix >= region.cols || iy >= region.rows) return false;
  if (!region.at<uint8_t>(iy, ix)) return false;
  if (c.z() > depth.at<float>(iy, ix) * 1.005f + 0.3f) return false;
  return -(v.camera.R * n).dot(c.normalized()) >= min_cos;
}

const ImageBand& ViewSamplingCache::band(const TextureView& v, double detail, double shading) {
  for (const BandEntry& e : bands_)
    if (e.image == ImageKey::of(v.image) && e.landmarks == v.landmarks && e.detail == detail &&
        e.shading == shading)
      return e.band;
  bands_.push_back(
      {ImageKey::of(v.image), v.landmarks, detail, shading, band_pass(v, detail, shading)});
  return bands_.back().band;
}

const ViewSupport& ViewSamplingCache::support(const TextureView& v, const MeshView& mesh) {
  // FNV-1a over the mesh's 32-bit words: ~0.1 ms, where a z-buffer is ~3 ms.
  uint64_t h = 1469598103934665603ull;
  auto add = [&h](const void* data, size_t bytes) {
    const unsigned char* c = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i + 4 <= bytes; i += 4) {
      uint32_t w;
      std::memcpy(&w, c + i, 4);
      h = (h ^ w) * 1099511628211ull;
    }
  };
  add(mesh.vertices, sizeof(float) * 3 * static_cast<size_t>(mesh.num_vertices));
  add(mesh.triangles, sizeof(int32_t) * 3 * static_cast<size_t>(mesh.num_triangles));
  auto same_camera = [](const Camera& a, const Camera& b) {
    return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
           a.cx == b.cx && a.cy == b.cy && a.R == b.R && a.t == b.t;
  };
  for (const SupportEntry& e : supports_)
    if (e.image == ImageKey::of(v.image) && e.landmarks == v.landmarks &&
        same_camera(e.camera, v.camera) && e.mesh_hash == h)
      return e.support;
  supports_.push_back({ImageKey::of(v.image), v.landmarks, v.camera, h, ViewSupport::of(v, mesh)});
  return supports_.back().support;
}

std::vector<int32_t> visible_triangles(const FaceModel& model) {
  const std::vector<uint8_t> visible = visible_surface_mask(model);
  std::vector<int32_t> triangles;
  for (int t = 0; t < model.num_triangles(); ++t)
    if (visible[t])
      triangles.insert(triangles.end(), &model.triangles()[3 * t], &model.triangles()[3 * t + 3]);
  return triangles;
}

void check_views_with_cameras(const FaceModel& model, const std::vector<float>& x,
                              const std::vector<TextureView>& views, size_t reference,
                              const std::string& what) {
  if (x.size() != static_cast<size_t>(model.num_vertices()) * 3)
    throw Error(what + ": the mesh has the wrong number of vertices");
  if (reference >= views.size()) throw Error(what + ": the reference view is not one of the views");
  for (size_t k = 0; k < views.size(); ++k)
    if (views[k].image.type() != CV_8UC3 || views[k].image.empty())
      throw Error(what + ": view " + std::to_string(k) + " is not an 8-bit BGR image");
    else if (views[k].camera.width != views[k].image.cols ||
             views[k].camera.height != views[k].image.rows)
      throw Error(what + ": view " + std::to_string(k) + "'s camera is not the size of its image");
}

double robust_sd(std::vector<double> v) {
  if (v.empty()) return 0;
  for (double& x : v) x = std::abs(x);
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return 1.4826 * v[m];
}

}  // namespace headcast
