#include "core/texture/texture_evaluation.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"

namespace headcast {

namespace {

// The visible surface of `x` drawn with `texture` through `uv` (model.triangle_uv()'s
// indices): what both the face texture's and the atlas's renders are.
cv::Mat render_with_uvs(const FaceModel& model, const std::vector<float>& x, const cv::Mat& texture,
                        const std::vector<float>& uv, const Camera& camera, RenderOptions options) {
  if (x.size() != static_cast<size_t>(model.num_vertices()) * 3)
    throw Error("texture: the mesh to render has the wrong number of vertices");
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  options.texture = &texture;
  options.texture_tile = 0;
  options.triangle_mask = &mask;
  const MeshView mesh{
      x.data(),  model.num_vertices(),      model.triangles().data(), model.num_triangles(),
      uv.data(), model.triangle_uv().data()};
  return render_mesh(mesh, camera, options).color;
}

RenderOptions unlit() {
  RenderOptions o;
  o.lights.clear();
  o.ambient = 1.f;
  return o;
}

}  // namespace

cv::Mat render_textured_head(const FaceModel& model, const std::vector<float>& x,
                             const cv::Mat& face_bgr, const Camera& camera, RenderOptions options) {
  if (face_bgr.type() != CV_8UC3 || face_bgr.empty())
    throw Error("texture: the face texture is not 8-bit BGR");
  // Every UV that is not the face's goes out of tile 0 (u + 16: no tile the renderer draws).
  std::vector<float> uv = model.uv();
  const GeometryRange& face = model.geometries()[kFace];
  for (int i = 0; i < model.num_uvs(); ++i)
    if (i < face.uv_first || i > face.uv_last) uv[2 * i] += 16.f;
  return render_with_uvs(model, x, face_bgr, uv, camera, options);
}

cv::Mat render_texture_unlit(const FaceModel& model, const std::vector<float>& x,
                             const cv::Mat& face_bgr, const Camera& camera) {
  return render_textured_head(model, x, face_bgr, camera, unlit());
}

cv::Mat landmark_hull_mask(cv::Size size, const Landmarks2d& lm) {
  std::vector<cv::Point> pts, hull;
  for (const cv::Point2f& p : lm) pts.push_back(cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)));
  cv::convexHull(pts, hull);
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_8, 4);
  return mask;
}

cv::Rect landmark_window(cv::Size size, const Landmarks2d& lm, int margin) {
  const std::vector<cv::Point2f> pts(lm.begin(), lm.end());
  return (cv::boundingRect(pts) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
         cv::Rect(cv::Point(0, 0), size);
}

namespace {

cv::Mat grey32(const cv::Mat& bgr) {
  cv::Mat g, f;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  g.convertTo(f, CV_32F);
  return f;
}

void check_pair(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  if (a.type() != CV_8UC3 || b.type() != CV_8UC3 || a.size() != b.size() ||
      mask.size() != a.size() || mask.type() != CV_8U)
    throw Error("texture: images to compare must be 8-bit BGR of one size, with an 8-bit mask");
}

}  // namespace

double masked_ssim(const cv::Mat& a_bgr, const cv::Mat& b_bgr, const cv::Mat& mask) {
  check_pair(a_bgr, b_bgr, mask);
  const cv::Mat a = grey32(a_bgr), b = grey32(b_bgr);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  const auto blur = [](const cv::Mat& m) {
    cv::Mat o;
    cv::GaussianBlur(m, o, cv::Size(11, 11), 1.5);
    return o;
  };
  const cv::Mat mu_a = blur(a), mu_b = blur(b);
  const cv::Mat s_aa = blur(a.mul(a)) - mu_a.mul(mu_a);
  const cv::Mat s_bb = blur(b.mul(b)) - mu_b.mul(mu_b);
  const cv::Mat s_ab = blur(a.mul(b)) - mu_a.mul(mu_b);
  const cv::Mat num = (2 * mu_a.mul(mu_b) + c1).mul(2 * s_ab + c2);
  const cv::Mat den = (mu_a.mul(mu_a) + mu_b.mul(mu_b) + c1).mul(s_aa + s_bb + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  return cv::mean(map, mask)[0];
}

double masked_psnr(const cv::Mat& a_bgr, const cv::Mat& b_bgr, const cv::Mat& mask) {
  check_pair(a_bgr, b_bgr, mask);
  double sq = 0;
  long n = 0;
  for (int y = 0; y < a_bgr.rows; ++y) {
    const cv::Vec3b* pa = a_bgr.ptr<cv::Vec3b>(y);
    const cv::Vec3b* pb = b_bgr.ptr<cv::Vec3b>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < a_bgr.cols; ++x) {
      if (!m[x]) continue;
      for (int c = 0; c < 3; ++c) sq += std::pow(double(pa[x][c]) - pb[x][c], 2);
      n += 3;
    }
  }
  if (n == 0) throw Error("texture: the comparison mask is empty");
  const double mse = sq / n;
  return mse <= 1e-10 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

TextureAtlas texture_atlas(const FaceModel& model, const TextureResult& tex) {
  if (tex.face_bgr.type() != CV_8UC3 || tex.face_bgr.empty() || tex.head_bgr.type() != CV_8UC3 ||
      tex.head_bgr.empty() || tex.eyes_bgr.type() != CV_8UC3 || tex.eyes_bgr.empty())
    throw Error("texture: the atlas needs the face, head and eye textures (8-bit BGR)");
  const int s = tex.face_bgr.rows;
  TextureAtlas a;
  a.bgr.create(s, 3 * s, CV_8UC3);
  tex.face_bgr.copyTo(a.bgr(cv::Rect(0, 0, s, s)));
  cv::resize(tex.head_bgr, a.bgr(cv::Rect(s, 0, s, s)), cv::Size(s, s));
  cv::resize(tex.eyes_bgr, a.bgr(cv::Rect(2 * s, 0, s, s)), cv::Size(s, s));
  a.uv = model.uv();
  for (int i = 0; i < model.num_uvs(); ++i) {
    float& u = a.uv[2 * i];
    const int g = model.geometry_of_vertex(model.uv_vertex()[i]);
    if (g == kFace)
      u = u / 3;
    else if (g == kEyeballLeft || g == kEyeballRight)
      u = (u - std::floor(u)) / 3 + 2.f / 3;
    else if (std::floor(u) == 1)
      u = (u - 1) / 3 + 1.f / 3;
    else
      u += 16;  // no tile the renderer draws: the albedo
  }
  a.albedo = cv::Vec3f(tex.skin[0], tex.skin[1], tex.skin[2]) / 255.f;
  return a;
}

cv::Mat render_avatar(const FaceModel& model, const std::vector<float>& x,
                      const TextureAtlas& atlas, const Camera& camera, RenderOptions options) {
  options.albedo = atlas.albedo;
  return render_with_uvs(model, x, atlas.bgr, atlas.uv, camera, options);
}

cv::Mat render_avatar_unlit(const FaceModel& model, const std::vector<float>& x,
                            const TextureAtlas& atlas, const Camera& camera) {
  return render_avatar(model, x, atlas, camera, unlit());
}

namespace {

template <class Render>
TextureScore score_views(const std::vector<TextureView>& views, const Render& render_view) {
  TextureScore out;
  for (const TextureView& v : views) {
    const cv::Mat render = render_view(v.camera);
    if (render.size() != v.image.size())
      throw Error("texture: a view's camera is not the size of its image");
    const cv::Mat mask = landmark_hull_mask(v.image.size(), v.landmarks);
    ViewScore s;
    s.ssim = masked_ssim(render, v.image, mask);
    s.psnr = masked_psnr(render, v.image, mask);
    s.pixels = cv::countNonZero(mask);
    out.views.push_back(s);
    out.ssim += s.ssim / views.size();
    out.psnr += s.psnr / views.size();
  }
  return out;
}

}  // namespace

TextureScore evaluate_texture(const FaceModel& model, const std::vector<float>& x,
                              const cv::Mat& face_bgr, const std::vector<TextureView>& views) {
  return score_views(views,
                     [&](const Camera& c) { return render_texture_unlit(model, x, face_bgr, c); });
}

TextureScore evaluate_avatar(const FaceModel& model, const std::vector<float>& x,
                             const TextureAtlas& atlas, const std::vector<TextureView>& views) {
  return score_views(views,
                     [&](const Camera& c) { return render_avatar_unlit(model, x, atlas, c); });
}

}  // namespace headcast
