#include "core/landmarks/head_pose.h"

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Cholesky>
#include <opencv2/calib3d.hpp>

#include "core/common/error.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/render/camera.h"

namespace headcast {
namespace {

constexpr int kFirstInnerLandmark = 17;  // 0-based: landmark 18, the first brow point

struct Candidate {
  cv::Mat rvec, tvec;
  double rms = std::numeric_limits<double>::infinity();
};

Eigen::Matrix3d rotation_of(const cv::Mat& rvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r.at<double>(i, j);
  return m;
}

// A frontal head at the distance that makes the model's spread match the image's: the
// seed that keeps Levenberg-Marquardt out of the mirrored (face turned away) minimum.
Candidate frontal_guess(const std::vector<cv::Point2d>& img, const std::vector<cv::Point3d>& obj,
                        const PoseIntrinsics& k) {
  const size_t n = img.size();
  Eigen::Vector3d cm = Eigen::Vector3d::Zero();
  Eigen::Vector2d ci = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    cm += Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z);
    ci += Eigen::Vector2d(img[i].x, img[i].y);
  }
  cm /= double(n);
  ci /= double(n);
  double sm = 0, si = 0;
  for (size_t i = 0; i < n; ++i) {
    sm += Eigen::Vector2d(obj[i].x - cm.x(), obj[i].y - cm.y()).squaredNorm();
    si += (Eigen::Vector2d(img[i].x, img[i].y) - ci).squaredNorm();
  }
  if (si <= 0 || sm <= 0) throw Error("head pose: the landmarks are all at one point");
  const double z = k.fx * std::sqrt(sm / si);
  const Eigen::Matrix3d r0 = frontal_camera_from_model();
  const Eigen::Vector3d centre((ci.x() - k.cx) * z / k.fx, (ci.y() - k.cy) * z / k.fy, z);
  const Eigen::Vector3d t = centre - r0 * cm;
  Candidate c;
  c.rvec = (cv::Mat_<double>(3, 1) << M_PI, 0, 0);  // diag(1,-1,-1)
  c.tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  return c;
}

Candidate seed_from(const HeadPose& pose) {
  cv::Mat r(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = pose.camera_from_model(i, j);
  Candidate c;
  cv::Rodrigues(r, c.rvec);
  const Eigen::Vector3d& t = pose.translation_cm;
  c.tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  return c;
}

// Sum of squared reprojection errors (px^2) of the model points through the camera, or
// +inf if one of them is not in front of it.
double reprojection_cost(const Camera& cam, const std::vector<cv::Point2d>& img,
                         const std::vector<Eigen::Vector3d>& obj) {
  double sq = 0;
  for (size_t i = 0; i < obj.size(); ++i) {
    const Eigen::Vector3d X = cam.to_camera(obj[i]);
    if (X.z() <= 1e-9) return std::numeric_limits<double>::infinity();
    sq += (cam.pixel_of(X) - Eigen::Vector2d(img[i].x, img[i].y)).squaredNorm();
  }
  return sq;
}

// Refines a seed with Levenberg-Marquardt on the reprojection error, the camera moved in
// its own frame as the photometric fits move it (Camera::moved); empty if no pose near it
// has every point in front of the camera. In Eigen: OpenCV's iterative solvePnP, which this
// replaces, minimised the same cost through its C API and numeric plumbing at ~8x the
// instructions, and the 468-point pose of every tracked frame and texture view runs it
// (docs/PERFORMANCE.md).
std::optional<Candidate> refine(Candidate c, const std::vector<cv::Point2d>& img,
                                const std::vector<cv::Point3d>& obj_cv, const PoseIntrinsics& k) {
  Camera cam;
  cam.fx = k.fx;
  cam.fy = k.fy;
  cam.cx = k.cx;
  cam.cy = k.cy;
  cam.R = rotation_of(c.rvec);
  cam.t = Eigen::Vector3d(c.tvec.at<double>(0), c.tvec.at<double>(1), c.tvec.at<double>(2));
  std::vector<Eigen::Vector3d> obj;
  for (const cv::Point3d& p : obj_cv) obj.emplace_back(p.x, p.y, p.z);
  double cost = reprojection_cost(cam, img, obj);
  if (!std::isfinite(cost)) return std::nullopt;
  double lambda = 1e-3;
  for (int it = 0; it < 100; ++it) {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t i = 0; i < obj.size(); ++i) {
      const Eigen::Vector3d X = cam.to_camera(obj[i]);
      const Eigen::Vector2d r = cam.pixel_of(X) - Eigen::Vector2d(img[i].x, img[i].y);
      const Eigen::Matrix<double, 2, 3> P = cam.projection_jacobian(X);
      Eigen::Matrix3d skew;  // d(w x X)/dw = -[X]x
      skew << 0, X.z(), -X.y(), -X.z(), 0, X.x(), X.y(), -X.x(), 0;
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = P * skew;
      J.rightCols<3>() = P;
      A.noalias() += J.transpose() * J;
      b.noalias() -= J.transpose() * r;
    }
    bool accepted = false, converged = false;
    while (lambda < 1e12) {
      Eigen::Matrix<double, 6, 6> D = A;
      D.diagonal() *= 1 + lambda;
      const Eigen::Matrix<double, 6, 1> step = D.ldlt().solve(b);
      if (!step.allFinite()) return std::nullopt;
      const Camera next = cam.moved(step.head<3>(), step.tail<3>());
      const double next_cost = reprojection_cost(next, img, obj);
      if (next_cost < cost) {
        const double gain = cost - next_cost;
        cam = next;
        cost = next_cost;
        lambda = std::max(1e-9, lambda * 0.1);
        accepted = true;
        // Converged: the step no longer moves the pose or lowers the cost measurably.
        converged = gain <= 1e-12 * (cost + 1e-12) || step.norm() < 1e-12;
        break;
      }
      lambda *= 10;
    }
    if (!accepted || converged) break;
  }
  cv::Mat rm(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rm.at<double>(i, j) = cam.R(i, j);
  cv::Rodrigues(rm, c.rvec);
  c.tvec = (cv::Mat_<double>(3, 1) << cam.t.x(), cam.t.y(), cam.t.z());
  c.rms = std::sqrt(cost / double(img.size()));
  return c;
}

}  // namespace

PoseIntrinsics PoseIntrinsics::for_image(cv::Size image_size, double focal_px) {
  if (image_size.width <= 0 || image_size.height <= 0)
    throw Error("head pose: image size must be positive");
  PoseIntrinsics k;
  k.fx = k.fy = focal_px > 0 ? focal_px : double(image_size.width);
  k.cx = 0.5 * image_size.width;
  k.cy = 0.5 * image_size.height;
  return k;
}

HeadPose solve_head_pose(const std::vector<cv::Point2f>& image_points,
                         const std::vector<Eigen::Vector3d>& model_points, const PoseIntrinsics& k,
                         const HeadPose* guess) {
  if (image_points.size() != model_points.size())
    throw Error("head pose: " + std::to_string(image_points.size()) + " image points but " +
                std::to_string(model_points.size()) + " model points");
  if (image_points.size() < 6)
    throw Error("head pose needs at least 6 points, got " + std::to_string(image_points.size()));
  if (!(k.fx > 0 && k.fy > 0)) throw Error("head pose: focal length must be positive");
  std::vector<cv::Point2d> img;
  std::vector<cv::Point3d> obj;
  for (size_t i = 0; i < image_points.size(); ++i) {
    if (!std::isfinite(image_points[i].x) || !std::isfinite(image_points[i].y))
      throw Error("head pose: image point " + std::to_string(i) + " is not finite");
    img.emplace_back(image_points[i].x, image_points[i].y);
    obj.emplace_back(model_points[i].x(), model_points[i].y(), model_points[i].z());
  }
  const cv::Mat kmat = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);

  std::optional<Candidate> best;
  auto consider = [&](const Candidate& seed) {
    std::optional<Candidate> c;
    try {
      c = refine(seed, img, obj, k);
    } catch (const cv::Exception&) {
      return;  // degenerate configuration for this seed; another may still work
    }
    if (c && (!best || c->rms < best->rms)) best = c;
  };
  if (guess != nullptr) consider(seed_from(*guess));
  if (!best) {
    // Two seeds, keep the better: EPnP is exact for noise-free data but can land on a
    // flipped pose when the points are nearly planar; the frontal guess covers that case.
    consider(frontal_guess(img, obj, k));
    Candidate epnp;
    bool have_epnp = false;
    try {
      have_epnp = cv::solvePnP(obj, img, kmat, cv::noArray(), epnp.rvec, epnp.tvec, false,
                               cv::SOLVEPNP_EPNP);
    } catch (const cv::Exception&) {
    }
    if (have_epnp) consider(epnp);
  }
  if (!best) throw Error("head pose: no pose puts the landmarks in front of the camera");

  HeadPose pose;
  pose.camera_from_model = rotation_of(best->rvec);
  pose.translation_cm = {best->tvec.at<double>(0), best->tvec.at<double>(1),
                         best->tvec.at<double>(2)};
  const HeadRotation r =
      head_rotation_from_matrix(frontal_camera_from_model().transpose() * pose.camera_from_model);
  pose.yaw_deg = r.yaw_deg;
  pose.pitch_deg = r.pitch_deg;
  pose.roll_deg = r.roll_deg;
  pose.rms_reprojection_px = best->rms;
  pose.num_points = int(img.size());
  return pose;
}

LandmarkModelPoints LandmarkModelPoints::from_model(const FaceModel& model,
                                                    const std::vector<float>& shape) {
  const std::vector<float>& x = shape.empty() ? model.neutral() : shape;
  if (x.size() != size_t(model.num_vertices()) * 3)
    throw Error("head pose: shape has " + std::to_string(x.size()) + " floats, expected " +
                std::to_string(model.num_vertices() * 3));
  auto at = [&](int v) { return Eigen::Vector3d(x[v * 3], x[v * 3 + 1], x[v * 3 + 2]); };
  LandmarkModelPoints m;
  for (int i = 0; i < kNumLandmarks; ++i) {
    m.points[i] = at(model.landmark_vertices()[i]);
    m.jaw_substitutes[i] = at(model.landmark_jaw_substitutes()[i]);
  }
  m.dense = MeshIctCorrespondence::load().points(x);
  return m;
}

HeadPose estimate_head_pose(const std::array<cv::Point2f, 68>& landmarks,
                            const LandmarkModelPoints& model, const PoseIntrinsics& k,
                            JawHandling jaw, double turned_yaw_deg) {
  std::vector<cv::Point2f> img;
  std::vector<Eigen::Vector3d> obj;
  for (int i = kFirstInnerLandmark; i < 68; ++i) {
    img.push_back(landmarks[i]);
    obj.push_back(model.points[i]);
  }
  const HeadPose inner = jaw == JawHandling::kAllPoints ? HeadPose{} : solve_head_pose(img, obj, k);
  const bool turned = std::abs(inner.yaw_deg) > turned_yaw_deg;
  if (jaw == JawHandling::kDropWhenTurned && turned) return inner;

  // Yaw > 0 turns the subject's left side (landmarks 10-17) away from the camera. The
  // chin (landmark 9) is on neither side and always kept.
  const bool left_away = inner.yaw_deg > 0;
  for (int i = 0; i < kFirstInnerLandmark; ++i) {
    const bool left_side = i > 8, right_side = i < 8;
    const bool away = left_away ? left_side : right_side;
    const bool towards = left_away ? right_side : left_side;
    if (turned && jaw == JawHandling::kDropFarSide && away) continue;
    const bool substitute = turned && ((jaw == JawHandling::kFarSubstitutes && away) ||
                                       (jaw == JawHandling::kNearSubstitutes && towards));
    img.push_back(landmarks[i]);
    obj.push_back(substitute ? model.jaw_substitutes[i] : model.points[i]);
  }
  // The pose from landmarks 18-68 is close: start there instead of from scratch.
  return solve_head_pose(img, obj, k, jaw == JawHandling::kAllPoints ? nullptr : &inner);
}

}  // namespace headcast
