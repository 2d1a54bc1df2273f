#include "tools/eval/method_evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numeric>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/avatar/avatar_builder.h"
#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/fitting/landmark_fit.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/texture/texture_builder.h"
#include "core/texture/seam_score.h"
#include "core/texture/texture_evaluation.h"
#include "core/texture/view_alignment.h"
#include "core/tracking/face_tracker.h"
#include "core/tracking/frame_selector.h"
#include "tools/eval/synthetic_head_turn.h"
#include "tools/eval/now_error.h"
#include "tools/eval/now_ict.h"

namespace headcast::eval {
namespace {

// A still as the methods see it: the detected landmarks, or nothing where dlib found no face.
struct DetectedView {
  const EvalStill* still = nullptr;
  bool found = false;
  Landmarks2d landmarks;
  std::vector<cv::Point3f> mesh468;  // the mesh landmarker's points (empty for dlib)
  bool jaw_follows_outline = true;   // FaceLandmarks::jaw_follows_outline
};

double angle_error(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

// Mean distance over the defined points, % of the true outer inter-ocular distance.
double landmark_nme_pct(const EvalFrame& truth, const Landmarks2d& detected) {
  const double iod = cv::norm(truth.landmarks[36] - truth.landmarks[45]);
  double sum = 0;
  int n = 0;
  for (int i = 0; i < 68; ++i) {
    if (!truth.defined[i]) continue;
    sum += cv::norm(truth.landmarks[i] - detected[i]);
    ++n;
  }
  return n ? 100.0 * sum / n / iod : 0;
}

std::vector<Eigen::Vector3d> points_of(const std::vector<float>& xyz) {
  std::vector<Eigen::Vector3d> p(xyz.size() / 3);
  for (size_t i = 0; i < p.size(); ++i) p[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  return p;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

// The yaws of the novel views: beyond the ±30 degree stills the texture was made from.
constexpr double kNovelYawsDeg[] = {-60, -45, 45, 60};

struct Appearance {
  TextureScore back;                                   // rendered back into the input views
  std::array<double, std::size(kNovelYawsDeg)> novel{};  // SSIM per novel view
  double novel_mean = 0;
  SeamScore seam;
};

// The reconstructed head's camera for a novel view of the subject: the truth's novel camera
// composed with how the frontal view places our head in the truth's frame (our frontal PnP
// camera A, the truth's frontal camera B): X -> N(B^-1(A(X))). So a pose error of the
// reconstruction shows as it would to a viewer who turns the avatar.
Camera novel_camera(const Camera& ours_frontal, const Camera& truth_frontal, const Camera& truth_novel) {
  Camera c = truth_novel;
  const Eigen::Matrix3d RnBt = truth_novel.R * truth_frontal.R.transpose();
  c.R = RnBt * ours_frontal.R;
  c.t = RnBt * (ours_frontal.t - truth_frontal.t) + truth_novel.t;
  return c;
}

// The defined landmarks' hull: the face region that is compared.
cv::Mat defined_hull(const EvalFrame& f) {
  std::vector<cv::Point> pts;
  for (int i = 0; i < 68; ++i)
    if (f.defined[i] && std::isfinite(f.landmarks[i].x))
      pts.push_back(cv::Point(static_cast<int>(std::lround(f.landmarks[i].x)), static_cast<int>(std::lround(f.landmarks[i].y))));
  cv::Mat mask(f.image.size(), CV_8U, cv::Scalar(0));
  if (pts.size() < 3) return mask;
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  return mask;
}

// The texture of a head made from the views: rendered back into each, rendered at the novel
// yaws against the true head rendered there (both through the same renderer; the truth lit
// as its stills are by default, ours unlit as the texture is), and its seam score.
// The true head at the novel yaws: the same for every method.
std::vector<EvalFrame> novel_truths(const EvalSubject& subject) {
  EvalSubject seen = subject;
  if (!subject.novel_vertices_cm.empty()) seen.mesh.vertices_cm = subject.novel_vertices_cm;
  std::vector<EvalFrame> out;
  for (double yaw : kNovelYawsDeg) out.push_back(seen.render({yaw, 0, 0}));
  return out;
}

Appearance appearance(const FaceModel& model, const TextureBuilder& builder, const std::vector<EvalFrame>& truths,
                      const std::vector<float>& vertices, const std::vector<DetectedView>& views,
                      bool align_views, bool face_tile_only) {
  std::vector<TextureView> tviews;
  const DetectedView* frontal = nullptr;
  for (const DetectedView& v : views) {
    if (!v.found) continue;
    const EvalFrame& f = v.still->frame;
    FaceView view = FaceView::of_points(f.image, v.landmarks, f.intrinsics);
    view.landmarks.mesh468.assign(v.mesh468.begin(), v.mesh468.end());
    tviews.push_back(texture_view(view, vertices, model));
    if (v.still->slot == Slot::kFrontal) frontal = &v;
  }
  // As AvatarBuilder::textures does: the side views' cameras aligned on the frontal one.
  if (align_views) align_view_cameras(model, vertices, tviews, 0);
  const TextureResult tex = builder.build(vertices, tviews);
  Appearance out;
  // The avatar as a viewer shows it (face, head, eyes); face_tile_only: the face tile with
  // everything else flat grey, as the figures before 2026-12-25 were measured.
  const TextureAtlas atlas = texture_atlas(model, tex);
  out.back = face_tile_only ? evaluate_texture(model, vertices, tex.face_bgr, tviews)
                            : evaluate_avatar(model, vertices, atlas, tviews);
  out.seam = seam_score(tex.face_bgr, tex.photo_alpha, builder.layout().chart);
  if (!frontal) return out;
  const Camera& ours_frontal = tviews.front().camera;  // the frontal view comes first
  for (size_t k = 0; k < truths.size(); ++k) {
    const EvalFrame& truth = truths[k];
    const Camera cam = novel_camera(ours_frontal, frontal->still->frame.camera, truth.camera);
    const cv::Mat ours = face_tile_only ? render_texture_unlit(model, vertices, tex.face_bgr, cam)
                                        : render_avatar_unlit(model, vertices, atlas, cam);
    out.novel[k] = masked_ssim(ours, truth.image, defined_hull(truth));
    out.novel_mean += out.novel[k] / std::size(kNovelYawsDeg);
  }
  return out;
}

struct SelectionResult {
  double error_deg[3] = {0, 0, 0};
  int missing = 0;
};

// The tracker and the frame selector on a rendered head-turn video of the subject.
SelectionResult selection_on_video(const EvalSubject& subject, const FaceModel& model,
                                   Landmarker landmarker) {
  const HeadTurnScript script;
  const std::vector<HeadTurnFrame> frames = head_turn_frames(script);
  FaceTracker tracker(make_landmark_detector(landmarker), LandmarkModelPoints::from_model(model));
  FrameSelector selector;
  const EvalLighting lighting = varied_lighting(subject.seed + 99);
  for (const HeadTurnFrame& f : frames) {
    const EvalFrame frame = subject.render(f.rotation, lighting);
    const TrackedFace face = tracker.track(frame.image, f.timestamp_us, static_cast<uint64_t>(f.index));
    selector.offer(frame.image, face);
  }
  SelectionResult r;
  for (int s = 0; s < kNumSlots; ++s) {
    const auto& best = selector.best(static_cast<Slot>(s));
    if (!best) {
      ++r.missing;
      continue;
    }
    r.error_deg[s] = angle_error(frames.at(best->sequence).rotation.yaw_deg, selector.params().target_yaw_deg[s]);
  }
  return r;
}

}  // namespace

SetReport evaluate_set(const std::string& name, const std::vector<EvalSubject>& subjects, const FaceModel& model,
                       const HeadDatabase& db, LandmarkDetector& detector, const EvaluationOptions& o) {
  const ShapeReconstructor regions(model, db, o.shape);
  LandmarkFitter fitter = make_landmark_fitter(model);
  const MeshIctCorrespondence dense_table = MeshIctCorrespondence::load(o.dense_table);
  if (!o.dense_table.empty()) fitter.use_dense_points(dense_table);
  const ShapeMethods methods(regions, fitter, o.fit);
  const LandmarkModelPoints neutral_points = LandmarkModelPoints::from_model(model);
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  // One texture builder for every subject and method (its set-up is the costly part).
  TextureParams tp;
  tp.size = o.texture_size;
  tp.keep_photo_alpha = true;
  tp.fill_tone = o.fill_tone;
  if (o.inner_feather >= 0) tp.inner_feather = o.inner_feather;
  tp.eye_colours_from_photo = o.eye_colours_from_photo;
  const TextureBuilder builder(model, tp);

  SetReport report;
  report.name = name;
  report.subjects = static_cast<int>(subjects.size());
  std::vector<std::vector<double>> pooled(o.methods.size());
  std::vector<double> ssim_sum(o.methods.size(), 0), psnr_sum(o.methods.size(), 0), seconds_sum(o.methods.size(), 0);
  std::vector<double> novel_sum(o.methods.size(), 0), seam_sum(o.methods.size(), 0);
  std::vector<std::array<double, 4>> novel_yaw_sum(o.methods.size(), std::array<double, 4>{});
  std::vector<std::array<double, 3>> fit_pose_sum(o.methods.size(), {0, 0, 0});
  std::vector<int> fit_pose_n(o.methods.size(), 0);
  report.methods.resize(o.methods.size());
  double nme_sum = 0;
  struct PointSums {
    std::array<double, 68> sum{};
    std::array<int, 68> n{};
  } lm_frontal, lm_side;
  for (size_t k = 0; k < subjects.size(); ++k) {
    const EvalSubject& subject = subjects[k];
    const std::vector<EvalStill> stills = standard_views(subject);
    const std::vector<EvalFrame> truths = o.texture ? novel_truths(subject) : std::vector<EvalFrame>{};
    if (!o.stills_dir.empty()) write_stills(o.stills_dir, subject, stills);
    std::vector<DetectedView> detected;
    for (const EvalStill& still : stills) {
      DetectedView d;
      d.still = &still;
      const std::vector<FaceLandmarks> faces = detector.detect(still.frame.image);
      ++report.views;
      if (!faces.empty()) {
        d.found = true;
        d.landmarks = faces.front().points;
        d.mesh468.assign(faces.front().mesh468.begin(), faces.front().mesh468.end());
        d.jaw_follows_outline = faces.front().jaw_follows_outline;
        const auto& defined = still.frame.defined;
        if (o.exact_landmarks && std::all_of(defined.begin(), defined.end(), [](bool b) { return b; })) {
          d.landmarks = still.frame.landmarks;
          d.jaw_follows_outline = false;  // the projections of the landmark vertices
          // The 468 points too, where the head is an ICT one: the table's points projected.
          if (d.mesh468.size() == 468 && subject.mesh.vertices_cm.size() == model.neutral().size()) {
            const std::vector<Eigen::Vector3d> p = dense_table.points(subject.mesh.vertices_cm);
            for (int i = 0; i < 468; ++i) {
              const Eigen::Vector2d q = still.frame.camera.project(p[i]);
              d.mesh468[i].x = static_cast<float>(q.x());
              d.mesh468[i].y = static_cast<float>(q.y());
            }
          }
        }
        ++report.views_found;
        nme_sum += landmark_nme_pct(still.frame, d.landmarks);
        auto& per_point = still.slot == Slot::kFrontal ? lm_frontal : lm_side;
        for (int i = 0; i < 68; ++i)
          if (still.frame.defined[i]) {
            per_point.sum[i] += cv::norm(still.frame.landmarks[i] - d.landmarks[i]);
            ++per_point.n[i];
          }
        FaceLandmarks face;
        face.points = d.landmarks;
        face.mesh468.assign(d.mesh468.begin(), d.mesh468.end());
        const HeadPose p = estimate_face_pose(face, neutral_points, still.frame.intrinsics);
        report.pose_mae_deg[0] += angle_error(p.yaw_deg, still.frame.rotation.yaw_deg);
        report.pose_mae_deg[1] += angle_error(p.pitch_deg, still.frame.rotation.pitch_deg);
        report.pose_mae_deg[2] += angle_error(p.roll_deg, still.frame.rotation.roll_deg);
      }
      detected.push_back(d);
    }
    if (!detected.front().found) {
      if (o.verbose) std::fprintf(stderr, "%s: no face in the frontal still, skipped\n", subject.name.c_str());
      continue;
    }
    ++report.used;
    if (o.frontal_only) detected.resize(1);
    std::vector<FaceView> views;
    std::vector<const EvalFrame*> view_truth;
    for (const DetectedView& d : detected)
      if (d.found) {
        views.push_back(FaceView::of_points(d.still->frame.image, d.landmarks, d.still->frame.intrinsics));
        views.back().landmarks.mesh468.assign(d.mesh468.begin(), d.mesh468.end());
        views.back().landmarks.jaw_follows_outline = d.jaw_follows_outline;
        view_truth.push_back(&d.still->frame);
      }
    const std::vector<Eigen::Vector3d> scan_landmarks(subject.now_landmarks_mm.begin(),
                                                      subject.now_landmarks_mm.end());
    // NoW's own crop of the scan to the face, from its landmarks.
    const std::vector<Eigen::Vector3d> scan = now_face_crop(points_of(subject.scan_points_mm), scan_landmarks);
    if (o.verbose) std::fprintf(stderr, "%-12s", subject.name.c_str());
    for (size_t m = 0; m < o.methods.size(); ++m) {
      const MethodShape shape = methods.reconstruct(o.methods[m], views);
      seconds_sum[m] += shape.seconds;
      const NowShapeError e =
          now_shape_error(ict_surface_mm(model, shape.vertices, mask),
                          now_landmark_points(model, ict_vertices_mm(shape.vertices)), scan, scan_landmarks);
      pooled[m].insert(pooled[m].end(), e.distances_mm.begin(), e.distances_mm.end());
      report.methods[m].subject_mean_mm.push_back(e.mean_mm);
      if (shape.fit) {
        for (size_t v = 0; v < views.size(); ++v) {
          const HeadPose& p = shape.fit->poses[v];
          fit_pose_sum[m][0] += angle_error(p.yaw_deg, view_truth[v]->rotation.yaw_deg);
          fit_pose_sum[m][1] += angle_error(p.pitch_deg, view_truth[v]->rotation.pitch_deg);
          fit_pose_sum[m][2] += angle_error(p.roll_deg, view_truth[v]->rotation.roll_deg);
          ++fit_pose_n[m];
        }
      }
      if (o.texture) {
        const Appearance a = appearance(model, builder, truths, shape.vertices, detected, o.align_views,
                                            o.face_tile_render);
        ssim_sum[m] += a.back.ssim;
        psnr_sum[m] += a.back.psnr;
        novel_sum[m] += a.novel_mean;
        for (size_t k = 0; k < a.novel.size(); ++k) novel_yaw_sum[m][k] += a.novel[k];
        seam_sum[m] += a.seam.mean_de;
      }
      if (o.verbose) std::fprintf(stderr, " %s %.2f", shape_method_name(o.methods[m]), e.mean_mm);
    }
    if (o.verbose) std::fprintf(stderr, " (mean mm)\n");
    if (static_cast<int>(k) < o.selection_subjects) {
      const SelectionResult s = selection_on_video(subject, model, o.landmarker);
      ++report.selection_videos;
      report.selection_missing += s.missing;
      for (int i = 0; i < 3; ++i) {
        report.selection_error_deg[i] += s.error_deg[i];
        report.selection_worst_deg = std::max(report.selection_worst_deg, s.error_deg[i]);
      }
    }
  }
  if (report.views_found) {
    report.landmark_nme_pct = nme_sum / report.views_found;
    for (double& e : report.pose_mae_deg) e /= report.views_found;
  }
  for (int i = 0; i < 68; ++i) {
    report.landmark_error_frontal_px[i] = lm_frontal.n[i] ? lm_frontal.sum[i] / lm_frontal.n[i] : 0;
    report.landmark_error_side_px[i] = lm_side.n[i] ? lm_side.sum[i] / lm_side.n[i] : 0;
  }
  if (report.selection_videos)
    for (double& e : report.selection_error_deg) e /= report.selection_videos;
  for (size_t m = 0; m < o.methods.size(); ++m) {
    MethodReport& r = report.methods[m];
    r.method = o.methods[m];
    const std::vector<double>& d = pooled[m];
    if (d.empty()) continue;
    r.median_mm = median_of(d);
    r.mean_mm = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
    double sq = 0;
    for (double x : d) sq += (x - r.mean_mm) * (x - r.mean_mm);
    r.std_mm = std::sqrt(sq / d.size());
    r.texture_ssim = o.texture ? ssim_sum[m] / report.used : 0;
    r.texture_psnr = o.texture ? psnr_sum[m] / report.used : 0;
    r.novel_ssim = o.texture ? novel_sum[m] / report.used : 0;
    for (int k = 0; k < 4; ++k) r.novel_ssim_by_yaw[k] = o.texture ? novel_yaw_sum[m][k] / report.used : 0;
    r.seam_de = o.texture ? seam_sum[m] / report.used : 0;
    r.seconds = seconds_sum[m] / report.used;
    if (fit_pose_n[m])
      for (int i = 0; i < 3; ++i) r.fit_pose_mae_deg[i] = fit_pose_sum[m][i] / fit_pose_n[m];
  }
  return report;
}

std::string markdown_table(const SetReport& r) {
  std::ostringstream s;
  char line[512];
  std::snprintf(line, sizeof line,
                "**%s** — %d subjects (%d used), faces found in %d/%d stills; landmark NME %.2f %% of the outer "
                "inter-ocular distance; pose MAE (tracker, neutral head) yaw %.2f, pitch %.2f, roll %.2f deg\n\n",
                r.name.c_str(), r.subjects, r.used, r.views_found, r.views, r.landmark_nme_pct, r.pose_mae_deg[0],
                r.pose_mae_deg[1], r.pose_mae_deg[2]);
  s << line;
  s << "| method | shape median mm | mean mm | std mm | vs mean head (mean) | fit pose MAE y/p/r deg | texture SSIM / "
       "PSNR dB | novel-view SSIM -60/-45/+45/+60 (mean) | seam dE00 | shape time ms |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  const MethodReport* floor = nullptr;
  for (const MethodReport& m : r.methods)
    if (m.method == ShapeMethod::kMean) floor = &m;
  for (const MethodReport& m : r.methods) {
    char pose[64] = "—";
    if (m.fit_pose_mae_deg[0] > 0)
      std::snprintf(pose, sizeof pose, "%.2f / %.2f / %.2f", m.fit_pose_mae_deg[0], m.fit_pose_mae_deg[1],
                    m.fit_pose_mae_deg[2]);
    char vs[32] = "—";
    if (floor && floor->mean_mm > 0) std::snprintf(vs, sizeof vs, "%+.1f %%", 100.0 * (m.mean_mm / floor->mean_mm - 1));
    char ssim[32] = "—", novel[96] = "—", seam[16] = "—";
    if (m.texture_ssim > 0) {
      std::snprintf(ssim, sizeof ssim, "%.3f / %.1f", m.texture_ssim, m.texture_psnr);
      std::snprintf(novel, sizeof novel, "%.3f / %.3f / %.3f / %.3f (%.3f)", m.novel_ssim_by_yaw[0],
                    m.novel_ssim_by_yaw[1], m.novel_ssim_by_yaw[2], m.novel_ssim_by_yaw[3], m.novel_ssim);
      std::snprintf(seam, sizeof seam, "%.2f", m.seam_de);
    }
    std::snprintf(line, sizeof line, "| %s%s | %.3f | %.3f | %.3f | %s | %s | %s | %s | %s | %.1f |\n",
                  shape_method_name(m.method), m.method == kDefaultShapeMethod ? " (default)" : "", m.median_mm,
                  m.mean_mm, m.std_mm, vs, pose, ssim, novel, seam, 1e3 * m.seconds);
    s << line;
  }
  if (r.selection_videos) {
    std::snprintf(line, sizeof line,
                  "\nFrame selection on %d head-turn videos: |true yaw - target| of the chosen frame: frontal %.2f, "
                  "left (-30) %.2f, right (+30) %.2f deg (worst %.2f; %d slots empty)\n",
                  r.selection_videos, r.selection_error_deg[0], r.selection_error_deg[1], r.selection_error_deg[2],
                  r.selection_worst_deg, r.selection_missing);
    s << line;
  }
  return s.str();
}

}  // namespace headcast::eval
