#include "core/texture/depth_buffer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/texture/triangle_spans.h"

namespace headcast {

void render_depth(const MeshView& mesh, const Camera& cam, cv::Mat& depth_mat) {
  render_depth(mesh, cam, cv::Rect(0, 0, cam.width, cam.height), depth_mat);
}

void render_depth(const MeshView& mesh, const Camera& cam, const cv::Rect& window,
                  cv::Mat& depth_mat) {
  const int W = cam.width, H = cam.height;
  const cv::Rect clip = window & cv::Rect(0, 0, W, H);
  depth_mat.create(H, W, CV_32F);
  depth_mat.setTo(std::numeric_limits<float>::infinity());
  float* depth = depth_mat.ptr<float>();
  const size_t stride = depth_mat.step[0] / sizeof(float);

  const Eigen::Matrix3f R = cam.R.cast<float>();
  const Eigen::Vector3f t = cam.t.cast<float>();
  std::vector<Eigen::Vector3f> screen(mesh.num_vertices);  // (px, py, camera z), as render_mesh
  for (int v = 0; v < mesh.num_vertices; ++v) {
    const Eigen::Vector3f c = R * Eigen::Vector3f(mesh.vertices + 3 * v) + t;
    const float iz = c.z() > 1e-6f ? 1.f / c.z() : 0.f;
    screen[v] = {static_cast<float>(cam.fx) * c.x() * iz + static_cast<float>(cam.cx),
                 static_cast<float>(cam.fy) * c.y() * iz + static_cast<float>(cam.cy), c.z()};
  }
  for (int ti = 0; ti < mesh.num_triangles; ++ti) {
    const int32_t* tri = mesh.triangles + 3 * ti;
    const Eigen::Vector3f& a = screen[tri[0]];
    const Eigen::Vector3f& b = screen[tri[1]];
    const Eigen::Vector3f& c = screen[tri[2]];
    if (a.z() <= 1e-3f || b.z() <= 1e-3f || c.z() <= 1e-3f) continue;
    // Front faces have negative signed area in y-down pixels (see render_mesh).
    const float area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (area >= 0.f) continue;
    if (std::max({a.x(), b.x(), c.x()}) < clip.x - 1 ||
        std::min({a.x(), b.x(), c.x()}) > clip.x + clip.width + 1 ||
        std::max({a.y(), b.y(), c.y()}) < clip.y - 1 ||
        std::min({a.y(), b.y(), c.y()}) > clip.y + clip.height + 1)
      continue;  // wholly outside the window (the spans below clip the rest exactly)
    // 1 / z is affine in the image: one plane per triangle, one add per pixel along
    // exact spans (triangle_spans.h) instead of three edge tests per bounding-box pixel.
    // The plane is taken about the first corner: a constant term about the image origin
    // would cancel to ~1e-5 relative error.
    const cv::Point2f q[3] = {{a.x(), a.y()}, {b.x(), b.y()}, {c.x(), c.y()}};
    const cv::Point2f e1 = q[1] - q[0], e2 = q[2] - q[0];
    const float det = e1.cross(e2);
    if (std::abs(det) < 1e-12f) continue;
    const float iza = 1.f / a.z(), d1 = 1.f / b.z() - iza, d2 = 1.f / c.z() - iza;
    const float gx = (d1 * e2.y - d2 * e1.y) / det, gy = (d2 * e1.x - d1 * e2.x) / det;
    for_each_triangle_span(q, clip, [&](int y, int x0, int x1) {
      float* row = depth + y * stride;
      float w = iza + gx * (x0 + 0.5f - q[0].x) + gy * (y + 0.5f - q[0].y);
      for (int x = x0; x < x1; ++x, w += gx) {
        const float z = 1.f / w;
        if (z < row[x]) row[x] = z;
      }
    });
  }
}

cv::Mat inside_silhouette(const cv::Mat& depth, const cv::Rect& window, const cv::Mat& kernel,
                          int iterations) {
  cv::Mat inside = cv::Mat::zeros(depth.size(), CV_8U);
  const cv::Rect box = window & cv::Rect(0, 0, depth.cols, depth.rows);
  if (box.empty()) return inside;
  const cv::Mat on_head = depth(box) < std::numeric_limits<float>::infinity();
  cv::erode(on_head, inside(box), kernel, cv::Point(-1, -1), iterations);
  return inside;
}

}  // namespace headcast
