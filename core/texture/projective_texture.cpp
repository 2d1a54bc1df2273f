#include "core/texture/projective_texture.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <mutex>

#include "core/common/error.h"
#include "core/render/head_render.h"  // visible_surface_mask
#include "core/model/face_model.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/skin_mask.h"
#include "core/texture/view_blend.h"

namespace headcast {

void view_visibility(const MeshView& mesh, const Camera& camera, const ProjectiveParams& params,
                     ViewVisibility& out) {
  render_depth(mesh, camera, out.depth);
  const int W = out.depth.cols, H = out.depth.rows;
  out.pixel_weight.create(H, W, CV_32F);
  out.pixel_weight.setTo(0);
  // The drawn area, plus a margin: distance transforms over the whole frame would cost
  // more than the rest of the view's work.
  int x0 = W, y0 = H, x1 = -1, y1 = -1;
  for (int y = 0; y < H; ++y) {
    const float* d = out.depth.ptr<float>(y);
    for (int x = 0; x < W; ++x)
      if (std::isfinite(d[x])) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = y;
      }
  }
  if (x1 < 0) return;
  const int margin = static_cast<int>(std::ceil(params.silhouette_falloff_px)) + 2;
  const cv::Rect roi = cv::Rect(cv::Point(x0 - margin, y0 - margin), cv::Point(x1 + margin + 1, y1 + margin + 1)) &
                       cv::Rect(0, 0, W, H);
  const cv::Mat d = out.depth(roi);
  // Two zero sets: background and the image border (the silhouette), and depth edges
  // between two drawn pixels (inside the head); each gets its own falloff length.
  out.good.create(roi.size(), CV_8U);
  out.edges.create(roi.size(), CV_8U);
  out.edges.setTo(255);
  for (int y = 0; y < roi.height; ++y) {
    const float* row = d.ptr<float>(y);
    const float* below = y + 1 < roi.height ? d.ptr<float>(y + 1) : nullptr;
    uint8_t* g = out.good.ptr<uint8_t>(y);
    uint8_t* e = out.edges.ptr<uint8_t>(y);
    uint8_t* e_below = below ? out.edges.ptr<uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < roi.width; ++x) {
      g[x] = std::isfinite(row[x]) ? 255 : 0;
      if (!g[x]) continue;
      if (x + 1 < roi.width && std::isfinite(row[x + 1]) && std::abs(row[x + 1] - row[x]) > params.depth_edge_cm)
        e[x] = e[x + 1] = 0;
      if (below && std::isfinite(below[x]) && std::abs(below[x] - row[x]) > params.depth_edge_cm)
        e[x] = e_below[x] = 0;
    }
  }
  if (roi.x == 0) out.good.col(0).setTo(0);
  if (roi.x + roi.width == W) out.good.col(roi.width - 1).setTo(0);
  if (roi.y == 0) out.good.row(0).setTo(0);
  if (roi.y + roi.height == H) out.good.row(roi.height - 1).setTo(0);
  // City-block distances in 8 bits: exact enough for falloffs a few pixels long, and
  // OpenCV's fast path (the float L2 transform cost 4x as much).
  cv::distanceTransform(out.good, out.dist, cv::DIST_L1, 3, CV_8U);
  cv::distanceTransform(out.edges, out.edge_dist, cv::DIST_L1, 3, CV_8U);
  const float inv_sil = 1.f / std::max(1e-3f, params.silhouette_falloff_px);
  const float inv_edge = 1.f / std::max(1e-3f, params.depth_edge_falloff_px);
  for (int y = 0; y < roi.height; ++y) {
    const uint8_t* ds = out.dist.ptr<uint8_t>(y);
    const uint8_t* de = out.edge_dist.ptr<uint8_t>(y);
    float* w = out.pixel_weight.ptr<float>(roi.y + y) + roi.x;
    for (int x = 0; x < roi.width; ++x) w[x] = std::min({1.f, ds[x] * inv_sil, de[x] * inv_edge});
  }
}

ProjectiveTexturer::ProjectiveTexturer(const FaceModel& model, const FaceUvLayout& layout)
    : model_(model), layout_(layout) {
  for (int t : layout.triangles)
    for (int k = 0; k < 3; ++k) face_triangles_.push_back(model.triangles()[3 * t + k]);
  const std::vector<uint8_t> visible = visible_surface_mask(model);
  for (int t = 0; t < model.num_triangles(); ++t)
    if (visible[t])
      for (int k = 0; k < 3; ++k) occluders_.push_back(model.triangles()[3 * t + k]);
}

void project_views(const MeshView& surface, const std::vector<cv::Point2f>& texel_corners, float corner_scale,
                   const std::vector<float>& normals, const MeshView& occluders,
                   const std::vector<TextureView>& views, const ProjectiveParams& params, int work_size,
                   std::vector<ViewVisibility>& scratch, cv::Mat& colour, cv::Mat& coverage,
                   double* seconds_views) {
  const auto t0 = std::chrono::steady_clock::now();
  const int K = static_cast<int>(views.size());
  const float* x = surface.vertices;
  BlendInput in;
  in.depth_tolerance = params.depth_tolerance_cm;
  in.depth_tolerance_rel = params.depth_tolerance_rel;
  in.weight_floor = params.cos_floor;
  in.weight_power = params.cos_power;
  in.saturation = params.saturation;
  in.sharpness = params.sharpness;
  std::vector<Eigen::Vector3d> centre(K);
  scratch.resize(std::max<size_t>(scratch.size(), K));
  for (int k = 0; k < K; ++k) {
    if (views[k].image.type() != CV_8UC3 || views[k].image.empty())
      throw Error("texture: view " + std::to_string(k) + " is not an 8-bit BGR image");
    const Camera& cam = views[k].camera;
    if (cam.width != views[k].image.cols || cam.height != views[k].image.rows)
      throw Error("texture: view " + std::to_string(k) + "'s camera is not the size of its image");
    ViewVisibility& vis = scratch[k];
    view_visibility(occluders, cam, params, vis);
    vis.skin.release();
    if (params.skin_only) {
      try {
        // Softened by a 3x3 box so that the weight does not step at the mask's edge.
        vis.skin = skin_mask(views[k], vis.depth, params.skin);
        cv::Mat blurred, soft;
        cv::blur(vis.skin, blurred, cv::Size(3, 3));
        blurred.convertTo(soft, CV_32F, 1.0 / 255);
        cv::multiply(vis.pixel_weight, soft, vis.pixel_weight);
      } catch (const Error&) {
        // Too little clean cheek to learn the skin colour from (a tiny or overexposed
        // face): this view keeps the mesh's own weights rather than losing the texture.
      }
    }
    in.images.push_back({views[k].image, vis.depth, vis.pixel_weight});
    centre[k] = -cam.R.transpose() * cam.t;
  }
  if (seconds_views != nullptr)
    *seconds_views = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const int T = surface.num_triangles;
  in.triangles.reserve(T);
  in.sources.reserve(static_cast<size_t>(T) * K);
  for (int i = 0; i < T; ++i) {
    BlendTriangle bt;
    for (int c = 0; c < 3; ++c) bt.corners[c] = texel_corners[3 * i + c] * corner_scale;
    float bary[9];
    if (!barycentric_matrix(bt.corners, bary)) continue;
    const int32_t* v = surface.triangles + 3 * i;
    Eigen::Vector3d P[3];
    for (int c = 0; c < 3; ++c) P[c] = Eigen::Vector3d(x[3 * v[c]], x[3 * v[c] + 1], x[3 * v[c] + 2]);
    const Eigen::Vector3d n = (P[1] - P[0]).cross(P[2] - P[0]);
    bt.first_source = static_cast<int>(in.sources.size());
    for (int k = 0; k < K; ++k) {
      const Camera& cam = views[k].camera;
      if (n.dot(centre[k] - P[0]) <= 0) continue;  // back-facing in this view
      float cosv[3];
      float h[3][3];  // h[c] = K * X_cam of corner c: (fx X + cx Z, fy Y + cy Z, Z)
      bool any = false;
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d to_cam = (centre[k] - P[c]).normalized();
        const Eigen::Vector3d nc(normals[3 * v[c]], normals[3 * v[c] + 1], normals[3 * v[c] + 2]);
        cosv[c] = static_cast<float>(nc.dot(to_cam));
        any |= cosv[c] > params.cos_floor;
        const Eigen::Vector3d X = cam.to_camera(P[c]);
        h[c][0] = static_cast<float>(cam.fx * X.x() + cam.cx * X.z());
        h[c][1] = static_cast<float>(cam.fy * X.y() + cam.cy * X.z());
        h[c][2] = static_cast<float>(X.z());
      }
      if (!any) continue;
      TriangleSource ts;
      ts.source = k;
      for (int r = 0; r < 3; ++r) {
        const float row[3] = {h[0][r], h[1][r], h[2][r]};
        plane_through(bary, row, ts.m + 3 * r);
      }
      plane_through(bary, cosv, ts.weight);
      in.sources.push_back(ts);
    }
    bt.num_sources = static_cast<int>(in.sources.size()) - bt.first_source;
    if (bt.num_sources > 0) in.triangles.push_back(bt);
  }
  blend_views_into_new(in, true, work_size, colour, coverage);
}

void ProjectiveTexturer::partial_texture(const std::vector<float>& x, const std::vector<TextureView>& views,
                                         const ProjectiveParams& params, int work_size, cv::Mat& colour,
                                         cv::Mat& coverage, double* seconds_views, size_t evidence_view,
                                         ViewEvidence* evidence) const {
  if (x.size() != static_cast<size_t>(model_.num_vertices()) * 3)
    throw Error("texture: the mesh has " + std::to_string(x.size() / 3) + " vertices, the model " +
                std::to_string(model_.num_vertices()));
  const MeshView occluders{x.data(), model_.num_vertices(), occluders_.data(),
                           static_cast<int>(occluders_.size() / 3), nullptr, nullptr};
  const MeshView face{x.data(), model_.num_vertices(), face_triangles_.data(),
                      static_cast<int>(face_triangles_.size() / 3), nullptr, nullptr};
  // Normals over the face alone: at the lid and lip rims the sockets fold inwards and
  // would tilt the rim normals away from the camera.
  const std::vector<float> normals = vertex_normals(face);
  std::unique_lock<std::mutex> lock(workspace_mutex_, std::try_to_lock);
  Workspace own;
  Workspace& ws = lock.owns_lock() ? workspace_ : own;
  project_views(face, layout_.corners, static_cast<float>(work_size) / layout_.size, normals, occluders, views,
                params, work_size, ws.views, colour, coverage, seconds_views);
  if (evidence != nullptr && evidence_view < views.size()) {
    // Copies: the workspace is the next build's.
    evidence->depth = ws.views[evidence_view].depth.clone();
    evidence->skin = ws.views[evidence_view].skin.clone();
  }
}

}  // namespace headcast
