#pragma once
// The evaluation behind docs/EVALUATION.md's table (tools/method_eval runs it in full,
// tests/tools/eval/evaluation_subset_test.cpp on a small subset in CI): every shape method on
// held-out test heads (tools/eval/eval_scenes.h), each seen in a frontal and two ±30
// degree stills whose 68 landmarks dlib detects (as a user's photos would be), scored by
//   landmarks   NME: mean distance of the detected points to the exact projections over
//               the defined points, % of the outer inter-ocular distance (iBUG 37-46);
//   pose        MAE of yaw, pitch, roll (degrees): the tracker's estimate (PnP against the
//               neutral head) and, for methods that fit, the fit's own per-view poses;
//   shape       the NoW-style scan-to-mesh error (tools/eval/now_error.h), the distances
//               of all subjects of a set pooled: median, mean, std (mm);
//   texture     SSIM of the textured head rendered back into each view (projective
//               texture, core/texture/texture_evaluation.h), face region; SSIM of the
//               head at novel yaws (-60, -45, +45, +60) against the true head rendered
//               there (the defined landmarks' hull); the seam score between the photo
//               part of the face texture and its fill (core/texture/seam_score.h);
//   time        per reconstruction (shape only), this machine;
//   selection   optionally: the tracker and frame selector on a rendered head-turn video of
//               the subject; |true yaw of the chosen frame - slot target| per slot.
#include <string>
#include <vector>

#include "core/landmarks/landmarker.h"
#include "core/shape/shape_methods.h"
#include "core/texture/fill_tone.h"
#include "tools/eval/eval_scenes.h"

namespace headcast {
class FaceModel;
class HeadDatabase;
}  // namespace headcast

namespace headcast::eval {

struct EvaluationOptions {
  std::vector<ShapeMethod> methods = {ShapeMethod::kMean, ShapeMethod::kRegions, ShapeMethod::kFit,
                                      ShapeMethod::kRegionsFit, ShapeMethod::kRobustFit};
  bool texture = true;          // texture SSIM per method (~0.3 s per subject and method)
  int texture_size = 1024;      // enough for 640x480 views: the score is measured in the views
  FillToneParams fill_tone;     // the texture's fill (core/texture/fill_tone.h; default: the product's)
  bool align_views = true;      // the side views' cameras aligned before texturing (view_alignment.h)
  // Render-back and novel views of the face tile alone (eyes and the rest flat grey), as
  // measured before 2026-12-25; false: the whole avatar (face, head, eyes).
  bool face_tile_render = false;
  bool eye_colours_from_photo = true;  // TextureParams::eye_colours_from_photo
  float inner_feather = -1;     // the texture's band around enclosed gaps (TextureParams; < 0: the product's)
  int selection_subjects = 0;   // head-turn videos for the first N subjects of each set
  std::string stills_dir;       // non-empty: write every subject's stills here
  bool verbose = false;         // one line per subject on stderr
  // Diagnostics: the exact landmark projections instead of dlib's (views where a landmark
  // is undefined, i.e. Surrey heads, keep dlib's), to separate landmark from method error.
  bool exact_landmarks = false;
  // Only the frontal still for the shape (and the texture): the baseline "three views must
  // beat" (issue 10).
  bool frontal_only = false;
  Landmarker landmarker = kDefaultLandmarker;  // the stills' and the tracker's on the head-turn videos
  ShapeParams shape;            // the methods' parameters (defaults: the product's)
  ShapeMethodParams fit;
  std::string dense_table;      // dense-fit's 468-point table (empty: data/mediapipe/ict_correspondence.txt)
};

struct MethodReport {
  ShapeMethod method = ShapeMethod::kMean;
  double median_mm = 0, mean_mm = 0, std_mm = 0;  // pooled over the set's scan points
  std::vector<double> subject_mean_mm;            // per subject
  double texture_ssim = 0, texture_psnr = 0;      // rendered back into the input views: mean over subjects and views
  double novel_ssim = 0;                          // at yaw -60, -45, +45, +60 against the true head: mean
  double novel_ssim_by_yaw[4] = {0, 0, 0, 0};     // ... per yaw, in that order
  double seam_de = 0;                             // seam score (core/texture/seam_score.h): mean CIEDE2000
  double seconds = 0;                             // mean shape time per reconstruction
  double fit_pose_mae_deg[3] = {0, 0, 0};         // yaw, pitch, roll of the fit's poses (fit methods)
};

struct SetReport {
  std::string name;                 // "in-model" / "out-of-model"
  int subjects = 0, used = 0;       // used: a face was found in the frontal still
  int views = 0, views_found = 0;   // stills, and those where dlib found the face
  double landmark_nme_pct = 0;      // mean over the found views
  double pose_mae_deg[3] = {0, 0, 0};  // yaw, pitch, roll: the tracker's estimate
  std::vector<MethodReport> methods;
  // Mean detected-vs-exact landmark distance per point (px), frontal and side stills, over
  // the views where the point is defined.
  std::array<double, 68> landmark_error_frontal_px{}, landmark_error_side_px{};
  int selection_videos = 0;
  double selection_error_deg[3] = {0, 0, 0};  // Slot order: mean over the videos
  double selection_worst_deg = 0;
  int selection_missing = 0;                  // slots left empty
};

// Runs every method on the subjects. The detector finds the landmarks; the database and
// model make the methods.
SetReport evaluate_set(const std::string& name, const std::vector<EvalSubject>& subjects, const FaceModel& model,
                       const HeadDatabase& db, LandmarkDetector& detector, const EvaluationOptions& options);

// docs/EVALUATION.md's table rows for one set (markdown).
std::string markdown_table(const SetReport& report);

}  // namespace headcast::eval
