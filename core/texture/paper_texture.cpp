#include "core/texture/paper_texture.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/texture/piecewise_affine.h"
#include "core/texture/view_blend.h"

namespace headcast {

std::vector<cv::Point2f> paper_points(const Landmarks2d& lm, const PaperParams& p) {
  cv::Point2f c(0, 0);
  for (const cv::Point2f& q : lm) c += q;
  c /= static_cast<float>(lm.size());
  cv::Point2f brows(0, 0);
  for (int i = 17; i <= 26; ++i) brows += lm[i] / 10.f;
  const cv::Point2f up = p.forehead_extent * (brows - lm[8]);
  std::vector<cv::Point2f> out(lm.begin(), lm.end());
  for (int i = 4; i <= 12; ++i) out.push_back(c + (1.f + p.jaw_extent) * (lm[i] - c));  // chin
  for (int i = 17; i <= 26; ++i) out.push_back(lm[i] + up);                               // forehead
  return out;
}

PaperTriangulation paper_triangulation(const FaceUvLayout& layout, const PaperParams& params) {
  PaperTriangulation t;
  t.uv_points = paper_points(layout.landmarks, params);
  t.triangles = delaunay_triangles(t.uv_points);
  for (int i = 27; i <= 30; ++i) t.midline_x += layout.landmarks[i].x / 4.f;
  return t;
}

namespace {

float signed_area(const cv::Point2f& a, const cv::Point2f& b, const cv::Point2f& c) {
  return 0.5f * (b - a).cross(c - a);
}

}  // namespace

void paper_partial_texture(const PaperTriangulation& tri, int size, int work_size,
                           const std::vector<TextureView>& views, const PaperParams& params, cv::Mat& colour,
                           cv::Mat& coverage) {
  const float scale = static_cast<float>(work_size) / size;
  const int T = static_cast<int>(tri.triangles.size());
  const int K = static_cast<int>(views.size());
  const int P = static_cast<int>(tri.uv_points.size());
  std::vector<std::vector<cv::Point2f>> img_pts(K);
  for (int k = 0; k < K; ++k) {
    if (views[k].image.type() != CV_8UC3 || views[k].image.empty())
      throw Error("texture: view " + std::to_string(k) + " is not an 8-bit BGR image");
    img_pts[k] = paper_points(views[k].landmarks, params);
  }

  // ratio[t * K + k]: image area / UV area of triangle t in view k, 0 where k may not paint t.
  std::vector<float> ratio(static_cast<size_t>(T) * K, 0.f), best(T, 0.f);
  for (int t = 0; t < T; ++t) {
    const cv::Vec3i& v = tri.triangles[t];
    const float a_uv = signed_area(tri.uv_points[v[0]], tri.uv_points[v[1]], tri.uv_points[v[2]]);
    const float cx = (tri.uv_points[v[0]].x + tri.uv_points[v[1]].x + tri.uv_points[v[2]].x) / 3.f;
    for (int k = 0; k < K; ++k) {
      const double yaw = views[k].yaw_deg;
      // yaw > 0: the camera sees the subject's right, which is the tile's left (small x).
      if (std::abs(yaw) >= params.frontal_yaw_deg && (yaw > 0 ? cx > tri.midline_x : cx < tri.midline_x)) continue;
      const auto& q = img_pts[k];
      const float r = signed_area(q[v[0]], q[v[1]], q[v[2]]) / a_uv;
      if (r <= 0.f) continue;  // folded over in this view
      ratio[t * K + k] = r;
      best[t] = std::max(best[t], r);
    }
  }
  // Per view and point: the mean relative weight of the triangles around the point.
  std::vector<float> point_w(static_cast<size_t>(P) * K, 0.f), point_n(P, 0.f);
  for (int t = 0; t < T; ++t)
    for (int c = 0; c < 3; ++c) {
      const int p = tri.triangles[t][c];
      point_n[p] += 1.f;
      for (int k = 0; k < K; ++k) {
        if (ratio[t * K + k] <= 0.f) continue;
        point_w[p * K + k] += std::pow(ratio[t * K + k] / best[t], static_cast<float>(params.area_power));
      }
    }
  for (int p = 0; p < P; ++p)
    for (int k = 0; k < K; ++k)
      if (point_n[p] > 0) point_w[p * K + k] /= point_n[p];

  BlendInput in;
  in.saturation = params.saturation;
  in.sharpness = params.sharpness;
  for (const TextureView& v : views) in.images.push_back({v.image, cv::Mat(), cv::Mat()});
  for (int t = 0; t < T; ++t) {
    BlendTriangle bt;
    for (int c = 0; c < 3; ++c) bt.corners[c] = tri.uv_points[tri.triangles[t][c]] * scale;
    float bary[9];
    if (!barycentric_matrix(bt.corners, bary)) continue;
    bt.first_source = static_cast<int>(in.sources.size());
    for (int k = 0; k < K; ++k) {
      if (ratio[t * K + k] <= 0.f) continue;
      TriangleSource ts;
      ts.source = k;
      cv::Point2f from[3];
      float w[3];
      for (int c = 0; c < 3; ++c) {
        from[c] = img_pts[k][tri.triangles[t][c]];
        w[c] = point_w[tri.triangles[t][c] * K + k];
      }
      inverse_affine(from, bt.corners, ts.m);
      plane_through(bary, w, ts.weight);
      in.sources.push_back(ts);
    }
    bt.num_sources = static_cast<int>(in.sources.size()) - bt.first_source;
    if (bt.num_sources > 0) in.triangles.push_back(bt);
  }
  blend_views_into_new(in, false, work_size, colour, coverage);
}

}  // namespace headcast
