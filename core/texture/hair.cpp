#include "core/texture/hair.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/face_uv.h"
#include "core/texture/image_band.h"
#include "core/texture/skin_mask.h"
#include "core/texture/triangle_spans.h"

namespace headcast {
namespace {

Eigen::Vector3d vertex(const std::vector<float>& x, int v) {
  return {x[3 * v], x[3 * v + 1], x[3 * v + 2]};
}

// Rasterises a per-vertex value over triangles given by their texel corners, into `out`
// (CV_32F, kept where no triangle covers a texel).
// Returns the rows it wrote: the hair is on the top of the head, a small part of the face
// tile, and the blend need not visit the rest.
cv::Range rasterise(const std::vector<cv::Point2f>& corners,
                    const std::vector<int32_t>& vertex_of_corner, const std::vector<float>& value,
                    cv::Mat& out) {
  cv::Range rows(out.rows, 0);
  for (size_t t = 0; t + 2 < corners.size(); t += 3) {
    const float v0 = value[vertex_of_corner[t]], v1 = value[vertex_of_corner[t + 1]],
                v2 = value[vertex_of_corner[t + 2]];
    if (v0 <= 0 && v1 <= 0 && v2 <= 0) continue;
    const cv::Point2f* q = &corners[t];
    const cv::Point2f e1 = q[1] - q[0], e2 = q[2] - q[0];
    const float det = static_cast<float>(e1.cross(e2));
    if (std::abs(det) < 1e-9f) continue;
    for_each_triangle_span(q, out.cols, out.rows, [&](int y, int x0, int x1) {
      rows.start = std::min(rows.start, y);
      rows.end = std::max(rows.end, y + 1);
      float* row = out.ptr<float>(y);
      for (int xx = x0; xx < x1; ++xx) {
        const cv::Point2f d = cv::Point2f(xx + 0.5f, y + 0.5f) - q[0];
        const float b1 = std::clamp(static_cast<float>(d.cross(e2)) / det, 0.f, 1.f);
        const float b2 = std::clamp(static_cast<float>(e1.cross(d)) / det, 0.f, 1.f);
        row[xx] = std::clamp(v0 + b1 * (v1 - v0) + b2 * (v2 - v0), 0.f, 1.f);
      }
    });
  }
  return rows;
}

}  // namespace

HairEstimate estimate_hair(const FaceModel& model, const std::vector<float>& mesh,
                           const TextureView& view, const HairParams& p) {
  return estimate_hair(model, mesh, view, visible_triangles(model), p);
}

HairEstimate estimate_hair(const FaceModel& model, const std::vector<float>& mesh,
                           const TextureView& view, const std::vector<int32_t>& tris,
                           const HairParams& p) {
  if (!p.enabled || view.image.empty() || view.camera.width != view.image.cols) return {};
  const MeshView surface{mesh.data(), model.num_vertices(),
                         tris.data(), static_cast<int>(tris.size() / 3),
                         nullptr,     nullptr};
  cv::Mat depth;
  render_depth(surface, view.camera, depth);
  cv::Mat skin;
  try {
    skin = skin_mask(view, depth, SkinMaskParams{});
  } catch (const Error&) {
    return {};  // no clean cheek to learn the skin colour from
  }
  return estimate_hair(view, depth, skin, p);
}

HairEstimate estimate_hair(const TextureView& view, const cv::Mat& depth, const cv::Mat& skin,
                           const HairParams& p) {
  HairEstimate out;
  if (!p.enabled || view.image.empty() || depth.size() != view.image.size() ||
      skin.size() != view.image.size())
    return out;
  const Landmarks2d& lm = view.landmarks;
  const float iod = static_cast<float>(cv::norm(lm[36] - lm[45]));
  if (!(iod > 4)) return out;
  float brow_top = 1e9f;
  for (int i = 17; i <= 26; ++i) brow_top = std::min(brow_top, lm[i].y);
  const int x0 = std::max(0, static_cast<int>(std::ceil(lm[17].x))),
            x1 = std::min(view.image.cols - 1, static_cast<int>(std::floor(lm[26].x)));
  const int y_start = static_cast<int>(brow_top - p.skip_iod * iod);
  const Eigen::Matrix3d Rt = view.camera.R.transpose();
  std::vector<uint8_t> b, g, r;
  std::vector<double> ys, zs;
  int columns = 0, with_hairline = 0;
  for (int x = x0; x <= x1; x += std::max(1, static_cast<int>(iod / 40))) {
    int run = 0, hairline = -1;
    bool on_head = false;
    for (int y = std::min(y_start, view.image.rows - 1); y >= 0; --y) {
      if (!std::isfinite(depth.at<float>(y, x))) break;  // above the head
      on_head = true;
      run = skin.at<uint8_t>(y, x) ? 0 : run + 1;
      if (run >= p.run_px) {
        hairline = y + p.run_px - 1;
        break;
      }
    }
    if (!on_head) continue;
    ++columns;
    if (hairline < 0) continue;
    // A thin non-skin sliver at the top of the mesh is the background where the fitted head
    // is taller than the real one, not hair: hair reaches up over the head.
    int top = hairline;
    while (top > 0 && std::isfinite(depth.at<float>(top - 1, x))) --top;
    if (hairline - top < p.min_hair_iod * iod) continue;
    // And it covers the scalp: a few dark patches at the top of a bald forehead do not.
    int covered = 0;
    for (int y = top; y <= hairline; ++y) covered += skin.at<uint8_t>(y, x) == 0;
    if (covered < p.min_cover * (hairline - top + 1)) continue;
    ++with_hairline;
    for (int y = hairline; y >= 0 && std::isfinite(depth.at<float>(y, x)); --y)
      if (!skin.at<uint8_t>(y, x)) {
        const cv::Vec3b c = view.image.at<cv::Vec3b>(y, x);
        b.push_back(c[0]), g.push_back(c[1]), r.push_back(c[2]);
      }
    const double z = depth.at<float>(hairline, x);
    const Eigen::Vector3d cam((x + 0.5 - view.camera.cx) * z / view.camera.fx,
                              (hairline + 0.5 - view.camera.cy) * z / view.camera.fy, z);
    const Eigen::Vector3d m = Rt * (cam - view.camera.t);
    ys.push_back(m.y());
    zs.push_back(m.z());
  }
  if (columns == 0) return out;
  out.columns = static_cast<float>(with_hairline) / columns;
  if (out.columns < p.min_columns || b.size() < 20) return out;
  const auto median = [](auto& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const cv::Vec3b colour(median(b), median(g), median(r));
  // Where the fitted head is taller than the person, what lies "above the hairline" on the
  // mesh is the wall behind: the image's outer frame (off the mesh) shows the same colour.
  std::vector<uint8_t> fb, fg, fr;
  const int bx = std::max(1, view.image.cols / 25), by = std::max(1, view.image.rows / 25);
  for (int y = 0; y < view.image.rows; ++y)
    for (int x = 0; x < view.image.cols; ++x) {
      if (y >= by && x >= bx && x < view.image.cols - bx) continue;  // the top rows and the sides
      if (std::isfinite(depth.at<float>(y, x))) continue;
      const cv::Vec3b c = view.image.at<cv::Vec3b>(y, x);
      fb.push_back(c[0]), fg.push_back(c[1]), fr.push_back(c[2]);
    }
  if (fb.size() >= 20) {
    const cv::Vec3d wall(median(fb), median(fg), median(fr));
    if (cv::norm(cv::Vec3d(colour[0], colour[1], colour[2]) - wall) < p.min_background_distance)
      return out;
  }
  out.found = true;
  out.colour = colour;
  out.front_y_cm = static_cast<float>(median(ys));
  out.front_z_cm = static_cast<float>(median(zs));
  return out;
}

std::vector<float> hair_weights(const FaceModel& model, const std::vector<float>& x,
                                const HairEstimate& hair, const HairParams& p) {
  std::vector<float> w(model.num_vertices(), 0.f);
  if (!hair.found) return w;
  const GeometryRange& head = model.geometries()[kHeadNeck];
  double back_z = 1e9;
  for (int v = head.v_first; v <= head.v_last; ++v) back_z = std::min(back_z, double(x[3 * v + 2]));
  const double nape_y = vertex(x, model.landmark_vertices()[33]).y();
  const double depth = std::max(1.0, hair.front_z_cm - back_z);
  for (int g : {kFace, kHeadNeck}) {
    const GeometryRange& range = model.geometries()[g];
    for (int v = range.v_first; v <= range.v_last; ++v) {
      const double y = x[3 * v + 1], z = x[3 * v + 2];
      const double behind = std::clamp((hair.front_z_cm - z) / depth, 0.0, 1.0);
      const double line = hair.front_y_cm - (hair.front_y_cm - nape_y) * behind;
      const double s = std::clamp((y - line) / std::max(1e-3f, p.band_cm) + 0.5, 0.0, 1.0);
      w[v] = static_cast<float>(s * s * (3 - 2 * s));
    }
  }
  return w;
}

cv::Mat hair_strands(int size, float contrast) {
  cv::Mat noise(size, size, CV_32F);
  cv::RNG rng(0x4a1e);
  rng.fill(noise, cv::RNG::NORMAL, 0, 1);
  // Streaks: long along v (rows), one or two texels across; blurred on a 3 x 3 tiling and
  // cut from its middle, so that the pattern repeats without a seam.
  cv::Mat tiled;
  cv::repeat(noise, 3, 3, tiled);
  cv::GaussianBlur(tiled, tiled, cv::Size(), 0.8, size / 24.0);
  noise = tiled(cv::Rect(size, size, size, size)).clone();
  cv::Scalar mean, sd;
  cv::meanStdDev(noise, mean, sd);
  cv::Mat out = (noise - mean[0]) * (contrast / std::max(1e-6, sd[0])) + 1.0;
  return out;
}

void paint_hair(const FaceModel& model, const FaceUvLayout& layout, const std::vector<float>& w,
                const cv::Vec3b& colour, const cv::Mat& strands, const cv::Mat& photo_alpha,
                cv::Mat& face_bgr, cv::Mat& head_bgr) {
  const auto& tri = model.triangles();
  const auto& tuv = model.triangle_uv();
  const auto& uv = model.uv();
  // weight may be coarser than the tile by an integer factor (the hairline's edge is soft:
  // 0.8 cm is ~100 texels at 2048, so a 4-texel step of the weight does not show).
  const auto blend = [&](cv::Mat& tile, const cv::Mat& weight, const cv::Mat* keep,
                         cv::Range rows) {
    const int f = tile.rows / weight.rows;
    for (int y = rows.start * f; y < std::min(tile.rows, rows.end * f); ++y) {
      cv::Vec3b* t = tile.ptr<cv::Vec3b>(y);
      const float* wt = weight.ptr<float>(y / f);
      const uint8_t* k = keep != nullptr && !keep->empty() ? keep->ptr<uint8_t>(y) : nullptr;
      const float* st = strands.ptr<float>(y % strands.rows);
      for (int xx = 0; xx < tile.cols; ++xx) {
        float a = wt[xx / f];
        if (a <= 0) continue;
        if (k != nullptr) a *= 1.f - k[xx] / 255.f;
        if (a <= 0) continue;
        const float g = st[xx % strands.cols];
        for (int c = 0; c < 3; ++c)
          t[xx][c] = cv::saturate_cast<uint8_t>((1 - a) * t[xx][c] + a * colour[c] * g);
      }
    }
  };
  // The head tile: its triangles' UVs are in tile 1 (u in [1, 2)).
  std::vector<cv::Point2f> corners;
  std::vector<int32_t> vertex_of;
  for (int t = 0; t < model.num_triangles(); ++t) {
    if (model.geometry_of_polygon(model.triangle_polygon()[t]) != kHeadNeck) continue;
    bool in_tile = true;
    for (int k = 0; k < 3; ++k) in_tile &= std::floor(uv[2 * tuv[3 * t + k]]) == 1.f;
    if (!in_tile) continue;
    for (int k = 0; k < 3; ++k) {
      const int i = tuv[3 * t + k];
      corners.push_back(uv_to_texel(uv[2 * i] - 1.f, uv[2 * i + 1], head_bgr.cols));
      vertex_of.push_back(tri[3 * t + k]);
    }
  }
  cv::Mat head_w(head_bgr.size(), CV_32F, cv::Scalar(0));
  blend(head_bgr, head_w, nullptr, rasterise(corners, vertex_of, w, head_w));
  // The face tile: its weights at a quarter of its size (at most 512), the layout scaled.
  corners.clear();
  vertex_of.clear();
  int coarse = face_bgr.cols;
  while (coarse > 512 && coarse % 2 == 0) coarse /= 2;
  const float scale = static_cast<float>(coarse) / layout.size;
  for (size_t k = 0; k < layout.triangles.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      corners.push_back(layout.corners[3 * k + c] * scale);
      vertex_of.push_back(tri[3 * layout.triangles[k] + c]);
    }
  cv::Mat face_w(coarse, coarse, CV_32F, cv::Scalar(0));
  blend(face_bgr, face_w, &photo_alpha, rasterise(corners, vertex_of, w, face_w));
}

}  // namespace headcast
