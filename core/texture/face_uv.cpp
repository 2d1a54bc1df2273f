#include "core/texture/face_uv.h"

#include <opencv2/imgproc.hpp>
#include <string>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/texture/triangle_spans.h"

namespace headcast {

FaceUvLayout face_uv_layout(const FaceModel& model, int size) {
  if (size < 16 || size > 8192)
    throw Error("texture: size " + std::to_string(size) + " is outside 16..8192");
  FaceUvLayout out;
  out.size = size;
  out.vertex_uv.assign(model.num_vertices(), -1);
  const auto& tri = model.triangles();
  const auto& tuv = model.triangle_uv();
  const auto& uv = model.uv();
  for (int t = 0; t < model.num_triangles(); ++t) {
    // By sub-geometry, not by floor(u): the eyeballs' own UVs lie in [0, 1] too.
    if (model.geometry_of_polygon(model.triangle_polygon()[t]) != kFace) continue;
    out.triangles.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const int i = tuv[3 * t + k];
      out.corners.push_back(uv_to_texel(uv[2 * i], uv[2 * i + 1], size));
      out.vertex_uv[tri[3 * t + k]] = i;
    }
  }
  for (int i = 0; i < kNumLandmarks; ++i) {
    const int u = out.vertex_uv[model.landmark_vertices()[i]];
    if (u < 0) throw Error("texture: landmark " + std::to_string(i + 1) + " has no face UV");
    out.landmarks[i] = uv_to_texel(uv[2 * u], uv[2 * u + 1], size);
  }

  out.chart = cv::Mat::zeros(size, size, CV_8U);
  for (size_t k = 0; k < out.triangles.size(); ++k)
    for_each_triangle_span(&out.corners[3 * k], size, size, [&](int y, int x0, int x1) {
      std::fill(out.chart.ptr<uint8_t>(y) + x0, out.chart.ptr<uint8_t>(y) + x1, uint8_t(255));
    });
  // Flood the non-chart texels from a one-texel frame around the tile: what the flood
  // reaches is outside the head border; what it cannot reach is a hole in the face.
  cv::Mat padded;
  cv::copyMakeBorder(out.chart, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(128), nullptr, cv::Scalar(0), cv::Scalar(0),
                4 | cv::FLOODFILL_FIXED_RANGE);
  out.outside = padded(cv::Rect(1, 1, size, size)) == 128;
  return out;
}

}  // namespace headcast
