#include "core/render/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace headcast {

std::vector<DirectionalLight> paper_five_lights() {
  auto light = [](float x, float y, float z, float intensity) {
    return DirectionalLight{Eigen::Vector3f(x, y, z).normalized(), intensity};
  };
  // Camera coordinates: towards the camera is -z, image left is -x, up is -y.
  return {light(0, 0, -1, 0.45f), light(-1, 0, -0.6f, 0.2f), light(1, 0, -0.6f, 0.2f),
          light(0, -1, -0.6f, 0.15f), light(0, 0.5f, -1, 0.1f)};
}

std::vector<float> vertex_normals(const MeshView& mesh) {
  std::vector<float> n(static_cast<size_t>(mesh.num_vertices) * 3, 0.f);
  const float* x = mesh.vertices;
  for (int t = 0; t < mesh.num_triangles; ++t) {
    const int* tri = mesh.triangles + 3 * t;
    const Eigen::Vector3f a(x + 3 * tri[0]), b(x + 3 * tri[1]), c(x + 3 * tri[2]);
    const Eigen::Vector3f face = (b - a).cross(c - a);  // length = 2 * area: area weighting
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) n[3 * tri[k] + d] += face[d];
  }
  for (int v = 0; v < mesh.num_vertices; ++v) {
    Eigen::Map<Eigen::Vector3f> nv(n.data() + 3 * v);
    const float len = nv.norm();
    if (len > 0) nv /= len;
  }
  return n;
}

namespace {

cv::Vec3f sample_bilinear(const cv::Mat& tex, float u, float v) {
  const float px = std::clamp(u * tex.cols - 0.5f, 0.f, tex.cols - 1.001f);
  const float py = std::clamp(v * tex.rows - 0.5f, 0.f, tex.rows - 1.001f);
  const int x0 = static_cast<int>(px), y0 = static_cast<int>(py);
  const float fx = px - x0, fy = py - y0;
  const cv::Vec3b& p00 = tex.at<cv::Vec3b>(y0, x0);
  const cv::Vec3b& p01 = tex.at<cv::Vec3b>(y0, x0 + 1);
  const cv::Vec3b& p10 = tex.at<cv::Vec3b>(y0 + 1, x0);
  const cv::Vec3b& p11 = tex.at<cv::Vec3b>(y0 + 1, x0 + 1);
  cv::Vec3f out;
  for (int c = 0; c < 3; ++c)
    out[c] = ((1 - fx) * (1 - fy) * p00[c] + fx * (1 - fy) * p01[c] + (1 - fx) * fy * p10[c] +
              fx * fy * p11[c]) / 255.f;
  return out;
}

}  // namespace

RenderOutput render_mesh(const MeshView& mesh, const Camera& cam, const RenderOptions& opt) {
  const int W = cam.width, H = cam.height;
  RenderOutput out;
  out.color = cv::Mat(H, W, CV_8UC3, cv::Scalar(opt.background[0], opt.background[1], opt.background[2]));
  out.depth = cv::Mat(H, W, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  out.triangle = cv::Mat(H, W, CV_32S, cv::Scalar(-1));

  // Project every vertex once; normals go to camera coordinates for the lights.
  const int V = mesh.num_vertices;
  std::vector<Eigen::Vector3f> screen(V);  // (px, py, camera z)
  const Eigen::Matrix3f R = cam.R.cast<float>();
  const Eigen::Vector3f t = cam.t.cast<float>();
  for (int v = 0; v < V; ++v) {
    const Eigen::Vector3f c = R * Eigen::Vector3f(mesh.vertices + 3 * v) + t;
    const float iz = c.z() > 1e-6f ? 1.f / c.z() : 0.f;
    screen[v] = {static_cast<float>(cam.fx) * c.x() * iz + static_cast<float>(cam.cx),
                 static_cast<float>(cam.fy) * c.y() * iz + static_cast<float>(cam.cy), c.z()};
  }
  const std::vector<float> normals = vertex_normals(mesh);

  // Pass 1: z-buffer with triangle ids. Shading happens once per visible pixel afterwards.
  float* depth = out.depth.ptr<float>();
  int32_t* tri_id = out.triangle.ptr<int32_t>();
  for (int ti = 0; ti < mesh.num_triangles; ++ti) {
    if (opt.triangle_mask != nullptr && (*opt.triangle_mask)[ti] == 0) continue;
    const int* tri = mesh.triangles + 3 * ti;
    const Eigen::Vector3f& a = screen[tri[0]];
    const Eigen::Vector3f& b = screen[tri[1]];
    const Eigen::Vector3f& c = screen[tri[2]];
    if (a.z() <= 1e-3f || b.z() <= 1e-3f || c.z() <= 1e-3f) continue;  // behind the camera
    // Model triangles are CCW from outside; the image y axis points down, so a
    // front-facing triangle has negative signed area in pixel coordinates.
    const float area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (area == 0.f || (opt.cull_backfaces && area > 0.f)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    if (x0 > x1 || y0 > y1) continue;
    const float inv_area = 1.f / area;
    const float iza = 1.f / a.z(), izb = 1.f / b.z(), izc = 1.f / c.z();
    for (int y = y0; y <= y1; ++y) {
      const float py = y + 0.5f;
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f;
        const float w0 = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) * inv_area;
        const float w1 = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) * inv_area;
        const float w2 = 1.f - w0 - w1;
        if (w0 < 0.f || w1 < 0.f || w2 < 0.f) continue;
        const float z = 1.f / (w0 * iza + w1 * izb + w2 * izc);  // perspective-correct depth
        const int idx = y * W + x;
        if (z < depth[idx]) {
          depth[idx] = z;
          tri_id[idx] = ti;
        }
      }
    }
  }

  // Pass 2: shade visible pixels with perspective-correct barycentrics.
  for (int y = 0; y < H; ++y) {
    cv::Vec3b* row = out.color.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      const int ti = tri_id[y * W + x];
      if (ti < 0) continue;
      const int* tri = mesh.triangles + 3 * ti;
      const Eigen::Vector3f& a = screen[tri[0]];
      const Eigen::Vector3f& b = screen[tri[1]];
      const Eigen::Vector3f& c = screen[tri[2]];
      const float px = x + 0.5f, py = y + 0.5f;
      const float area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      float w0 = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) / area;
      float w1 = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) / area;
      float w2 = 1.f - w0 - w1;
      w0 /= a.z();
      w1 /= b.z();
      w2 /= c.z();
      const float s = 1.f / (w0 + w1 + w2);
      w0 *= s;
      w1 *= s;
      w2 *= s;
      Eigen::Vector3f n = w0 * Eigen::Vector3f(normals.data() + 3 * tri[0]) +
                          w1 * Eigen::Vector3f(normals.data() + 3 * tri[1]) +
                          w2 * Eigen::Vector3f(normals.data() + 3 * tri[2]);
      n = (R * n).normalized();
      float shade = opt.ambient;
      for (const auto& l : opt.lights) shade += l.intensity * std::max(0.f, n.dot(l.towards_light));
      cv::Vec3f albedo = opt.albedo;
      if (opt.texture != nullptr && mesh.uv != nullptr && mesh.triangle_uv != nullptr) {
        const int* tuv = mesh.triangle_uv + 3 * ti;
        const float u = w0 * mesh.uv[2 * tuv[0]] + w1 * mesh.uv[2 * tuv[1]] + w2 * mesh.uv[2 * tuv[2]];
        const float v =
            w0 * mesh.uv[2 * tuv[0] + 1] + w1 * mesh.uv[2 * tuv[1] + 1] + w2 * mesh.uv[2 * tuv[2] + 1];
        if (static_cast<int>(std::floor(mesh.uv[2 * tuv[0]])) == opt.texture_tile)
          albedo = sample_bilinear(*opt.texture, u - opt.texture_tile, 1.f - v);
      }
      for (int ch = 0; ch < 3; ++ch)
        row[x][ch] = static_cast<uint8_t>(std::clamp(albedo[ch] * shade * 255.f + 0.5f, 0.f, 255.f));
    }
  }
  return out;
}

}  // namespace headcast
