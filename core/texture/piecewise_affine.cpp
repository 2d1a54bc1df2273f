#include "core/texture/piecewise_affine.h"

#include <map>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "core/common/error.h"
#include "core/texture/view_blend.h"

namespace headcast {

std::vector<cv::Vec3i> delaunay_triangles(const std::vector<cv::Point2f>& points) {
  if (points.size() < 3) throw Error("texture: a triangulation needs at least three points");
  cv::Rect2f box = cv::boundingRect(points);
  // Subdiv2D drops every triangle with a corner outside its rectangle: leave room.
  const float pad = 0.1f * std::max(box.width, box.height) + 1.f;
  cv::Subdiv2D subdiv(cv::Rect(static_cast<int>(std::floor(box.x - pad)), static_cast<int>(std::floor(box.y - pad)),
                               static_cast<int>(std::ceil(box.width + 2 * pad)),
                               static_cast<int>(std::ceil(box.height + 2 * pad))));
  std::map<std::pair<float, float>, int> index;  // Subdiv2D hands back coordinates, not ids
  for (size_t i = 0; i < points.size(); ++i) {
    if (index.emplace(std::make_pair(points[i].x, points[i].y), static_cast<int>(i)).second)
      subdiv.insert(points[i]);
  }
  if (index.size() < 3) throw Error("texture: a triangulation needs at least three distinct points");
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  std::vector<cv::Vec3i> out;
  for (const cv::Vec6f& t : list) {
    cv::Vec3i tri;
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      const auto it = index.find({t[2 * k], t[2 * k + 1]});
      ok = it != index.end();
      if (ok) tri[k] = it->second;
    }
    if (!ok) continue;  // a corner of Subdiv2D's outer virtual triangle
    const cv::Point2f a = points[tri[0]], b = points[tri[1]], c = points[tri[2]];
    if (std::abs((b - a).cross(c - a)) < 1e-9f) continue;
    out.push_back(tri);
  }
  return out;
}

void inverse_affine(const cv::Point2f from[3], const cv::Point2f to[3], float m[9]) {
  const cv::Mat a = cv::getAffineTransform(to, from);  // 2x3 double: to -> from
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) m[3 * r + c] = static_cast<float>(a.at<double>(r, c));
  m[6] = m[7] = 0.f;
  m[8] = 1.f;
}

void warp_piecewise_affine(const cv::Mat& src, const std::vector<cv::Point2f>& src_points,
                           const std::vector<cv::Point2f>& dst_points,
                           const std::vector<cv::Vec3i>& triangles, cv::Size dst_size, cv::Mat& dst,
                           cv::Mat& mask, const std::vector<uint8_t>* use) {
  if (src.type() != CV_8UC3 || src.empty()) throw Error("texture: the warp needs an 8-bit BGR image");
  if (src_points.size() != dst_points.size())
    throw Error("texture: the warp's two point sets differ in size");
  BlendInput in;
  in.images.push_back({src, cv::Mat(), cv::Mat()});
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (use != nullptr && (*use)[t] == 0) continue;
    BlendTriangle bt;
    cv::Point2f from[3];
    for (int k = 0; k < 3; ++k) {
      const int i = triangles[t][k];
      if (i < 0 || i >= static_cast<int>(src_points.size()))
        throw Error("texture: a warp triangle refers to point " + std::to_string(i) + ", which does not exist");
      bt.corners[k] = dst_points[i];
      from[k] = src_points[i];
    }
    bt.first_source = static_cast<int>(in.sources.size());
    bt.num_sources = 1;
    TriangleSource ts;
    inverse_affine(from, bt.corners, ts.m);
    ts.weight[0] = ts.weight[1] = 0.f;
    ts.weight[2] = 1.f;
    in.sources.push_back(ts);
    in.triangles.push_back(bt);
  }
  dst = cv::Mat::zeros(dst_size, CV_8UC3);
  mask = cv::Mat::zeros(dst_size, CV_8U);
  blend_views(in, false, dst, mask);
  mask.setTo(255, mask);
}

}  // namespace headcast
