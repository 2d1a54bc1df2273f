#include "core/texture/view_consistency.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"  // visible_surface_mask
#include "core/render/rasterizer.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/texture_evaluation.h"  // landmark_hull_mask

namespace headcast {
namespace {

// What one view shows: its blurred colour, and where on it the comparison may look
// (inside the landmark hull, off the eyes, off saturated pixels).
struct PreparedView {
  cv::Mat colour;  // CV_32FC3, blurred
  cv::Mat region;  // CV_8U
  cv::Mat
      clipped;    // CV_8U: 255 near pixels with a channel at the top of the range (no colour there)
  cv::Mat depth;  // z-buffer of the mesh
};

float eye_distance(const Landmarks2d& lm) { return static_cast<float>(cv::norm(lm[36] - lm[45])); }

PreparedView prepare(const TextureView& v, const MeshView& mesh, const ViewConsistencyParams& p) {
  if (v.image.type() != CV_8UC3 || v.image.empty())
    throw Error("view consistency: a view is not an 8-bit BGR image");
  PreparedView out;
  const double sigma =
      std::max(1.0, static_cast<double>(p.blur_eye_fraction * eye_distance(v.landmarks)));
  // Only the region's pixels (and their right and lower neighbours) are sampled, and it
  // lies in the landmarks' box: the images below are made in that box grown beyond the
  // reach of the dilation and erosion (the blur reads the pixels around the box), the same
  // values there as on the whole image in a fraction of the time.
  const int grow = 2 * cvCeil(2 * sigma) + 1, keep_off = 2 * cvCeil(3 * sigma) + 1;
  const cv::Rect box =
      landmark_window(v.image.size(), v.landmarks, std::max(grow, keep_off) / 2 + 4);
  out.colour = cv::Mat::zeros(v.image.size(), CV_32FC3);
  out.clipped = cv::Mat::zeros(v.image.size(), CV_8U);
  if (!box.empty()) {
    // The blur reads 4 sigma around each pixel: converted to float in a wider window.
    const cv::Rect wide = landmark_window(v.image.size(), v.landmarks,
                                          std::max(grow, keep_off) / 2 + 4 + cvCeil(4 * sigma));
    cv::Mat wide_f;
    v.image(wide).convertTo(wide_f, CV_32FC3);
    cv::Mat blurred;
    cv::GaussianBlur(wide_f, blurred, cv::Size(), sigma);
    blurred(box - wide.tl()).copyTo(out.colour(box));
  }
  out.region = landmark_hull_mask(v.image.size(), v.landmarks);
  // The eyes (lid lines 37-42, 43-48) grown by about a third of the eye's width: gaze,
  // blinks and catch lights differ from shot to shot, and they are dark against skin.
  for (int first : {36, 42}) {
    std::vector<cv::Point> eye;
    for (int i = first; i < first + 6; ++i)
      eye.push_back(cv::Point(cvRound(v.landmarks[i].x), cvRound(v.landmarks[i].y)));
    const int eye_grow = std::max(1, cvRound(0.12 * eye_distance(v.landmarks)));
    cv::fillConvexPoly(out.region, eye, cv::Scalar(0));
    cv::polylines(out.region, std::vector<std::vector<cv::Point>>{eye}, true, cv::Scalar(0),
                  2 * eye_grow);
  }
  // Saturated pixels have lost their colour (an overexposed cheek turns yellow-white):
  // mark them, grown by the blur, so that no sample mixes them in.
  render_depth(mesh, v.camera, box, out.depth);
  if (!box.empty()) {
    cv::Mat channels[3], max_channel;
    cv::split(v.image(box), channels);
    cv::max(channels[0], channels[1], max_channel);
    cv::max(max_channel, channels[2], max_channel);
    const cv::Mat saturated = max_channel >= 250;
    cv::dilate(saturated, out.clipped(box),
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(grow, grow)));
  }
  // Keep clear of the mesh's silhouette by the blur's reach and the mesh's error: there
  // the sample mixes in background (and the side view's far cheek is foreshortened anyway).
  out.region &= inside_silhouette(
      out.depth, box, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(keep_off, keep_off)));
  return out;
}

template <typename T>
T bilinear(const cv::Mat& m, double x, double y) {
  // Pixel centres at +0.5 (camera.h).
  const double fx = x - 0.5, fy = y - 0.5;
  const int x0 = std::clamp(static_cast<int>(std::floor(fx)), 0, m.cols - 2);
  const int y0 = std::clamp(static_cast<int>(std::floor(fy)), 0, m.rows - 2);
  const float ax = static_cast<float>(std::clamp(fx - x0, 0.0, 1.0)),
              ay = static_cast<float>(std::clamp(fy - y0, 0.0, 1.0));
  const T a = m.at<T>(y0, x0), b = m.at<T>(y0, x0 + 1), c = m.at<T>(y0 + 1, x0),
          d = m.at<T>(y0 + 1, x0 + 1);
  return (a * (1 - ax) + b * ax) * (1 - ay) + (c * (1 - ax) + d * ax) * ay;
}

// Where the view sees the vertex well: inside the image and the region, in front of the
// z-buffer, and facing the camera by at least min_cos.
bool sees(const TextureView& v, const PreparedView& pv, const Eigen::Vector3d& x,
          const Eigen::Vector3d& n, float min_cos, Eigen::Vector2d& pixel) {
  const Eigen::Vector3d c = v.camera.to_camera(x);
  if (c.z() <= 0) return false;
  pixel = v.camera.project(x);
  const int px = static_cast<int>(std::floor(pixel.x())),
            py = static_cast<int>(std::floor(pixel.y()));
  if (px < 1 || py < 1 || px >= v.image.cols - 1 || py >= v.image.rows - 1) return false;
  if (pv.region.at<uint8_t>(py, px) == 0 || pv.clipped.at<uint8_t>(py, px) != 0) return false;
  if (c.z() > pv.depth.at<float>(py, px) * 1.005f + 0.3f) return false;
  const Eigen::Vector3d normal_cam = v.camera.R * n;
  return -normal_cam.dot(c.normalized()) >= min_cos;
}

double ncc(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = a.size();
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

// Shading divided out of the grey values: a view's grey g_i at points with camera-frame
// normals n_i is fitted by second-order spherical harmonics of n_i (which hold ~99% of any
// distant lighting's Lambertian shading: Ramamoorthi and Hanrahan 2001), as if the albedo
// were constant, and g_i / fit_i is what is left: the albedo up to the fit's errors.
std::vector<double> albedo(const std::vector<double>& grey, const std::vector<Eigen::Vector3d>& n) {
  const int m = static_cast<int>(grey.size());
  Eigen::MatrixXd a(m, 9);
  Eigen::VectorXd b(m);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d& v = n[i];
    a.row(i) << 1, v.x(), v.y(), v.z(), v.x() * v.y(), v.x() * v.z(), v.y() * v.z(),
        v.x() * v.x() - v.y() * v.y(), 3 * v.z() * v.z() - 1;
    b[i] = grey[i];
  }
  const Eigen::VectorXd c =
      (a.transpose() * a + 1e-6 * Eigen::MatrixXd::Identity(9, 9)).ldlt().solve(a.transpose() * b);
  const Eigen::VectorXd fit = a * c;
  std::vector<double> out(m);
  for (int i = 0; i < m; ++i) out[i] = grey[i] / std::max(fit[i], 1.0);
  return out;
}

double stddev(const std::vector<double>& v) {
  double m = 0, s = 0;
  for (double x : v) m += x;
  m /= v.size();
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / v.size());
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

ViewConsistency compare_views(const FaceModel& model, const std::vector<float>& x,
                              const TextureView& reference, const TextureView& other,
                              const ViewConsistencyParams& p) {
  if (x.size() != static_cast<size_t>(model.num_vertices()) * 3)
    throw Error("view consistency: the mesh has the wrong number of vertices");
  const std::vector<uint8_t> visible = visible_surface_mask(model);
  std::vector<int32_t> triangles;
  for (int t = 0; t < model.num_triangles(); ++t)
    if (visible[t])
      triangles.insert(triangles.end(), &model.triangles()[3 * t], &model.triangles()[3 * t + 3]);
  const MeshView mesh{x.data(), model.num_vertices(), triangles.data(),
                      static_cast<int>(triangles.size() / 3)};
  const std::vector<float> normals = vertex_normals(mesh);
  const PreparedView pr = prepare(reference, mesh, p), po = prepare(other, mesh, p);

  std::vector<double> r[2], g[2], grey[2];
  std::vector<Eigen::Vector3d> normal_cam[2];
  const GeometryRange& face = model.geometries()[kFace];
  for (int v = face.v_first; v <= face.v_last; ++v) {
    const Eigen::Vector3d pos(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
    const Eigen::Vector3d n(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
    Eigen::Vector2d a, b;
    if (!sees(reference, pr, pos, n, p.min_cos, a) || !sees(other, po, pos, n, p.min_cos, b))
      continue;
    int k = 0;
    for (const auto& [pv, px] : {std::pair{&pr, a}, std::pair{&po, b}}) {
      const cv::Vec3f c = bilinear<cv::Vec3f>(pv->colour, px.x(), px.y());
      const double sum = std::max(1.0, static_cast<double>(c[0] + c[1] + c[2]));
      grey[k].push_back(sum);
      r[k].push_back(c[2] / sum);
      g[k].push_back(c[1] / sum);
      normal_cam[k].push_back((k == 0 ? reference : other).camera.R * n);
      ++k;
    }
  }
  ViewConsistency out;
  out.points = static_cast<int>(r[0].size());
  if (out.points < std::max(p.min_points, 2)) return out;
  out.chroma_distance = 1000 * std::hypot(median(r[0]) - median(r[1]), median(g[0]) - median(g[1]));
  // A grey (or nearly grey) view, such as an untextured render or a black-and-white
  // photo, has no colour pattern to correlate (an NCC of JPEG noise is ~0), and its grey
  // pattern may be nothing but shading the fit leaves: neither counts against the pair,
  // both are taken as matching (1). The chroma distance still tells grey from colour.
  out.chroma_sd = std::min(stddev(r[0]), stddev(r[1]));
  const bool colourless = out.chroma_sd < p.min_chroma_sd;
  out.albedo_ncc =
      colourless ? 1 : ncc(albedo(grey[0], normal_cam[0]), albedo(grey[1], normal_cam[1]));
  out.chroma_ncc = colourless ? 1 : 0.5 * (ncc(r[0], r[1]) + ncc(g[0], g[1]));
  out.score = out.chroma_distance / p.chroma_scale - out.chroma_ncc - out.albedo_ncc;
  out.same_person = out.score <= p.max_score;
  return out;
}

}  // namespace headcast
