# Regenerates scripts/mutants/*.patch from (file, old, new) triples against the current tree
# (run it after the code moved under a patch; each `old` must occur exactly once).
#   python3 scripts/mutants/make_patches.py
import difflib, os, sys
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
M = [
 # name, file, old, new, targets, tests regex, what
 ("01-codec-step-coarser", "service/wire/position_codec.h",
  "constexpr float kDeltaStepM = 1e-5f;", "constexpr float kDeltaStepM = 1e-3f;",
  "service_tests", "PositionCodec", "planted bug 1 of issue 16: INT16_DELTA steps 100x coarser"),
 ("02-selector-bell-one", "core/tracking/frame_selector.cpp",
  "double bell(double v, double limit) { return std::max(0.0, 1 - (v / limit) * (v / limit)); }",
  "double bell(double, double) { return 1; }",
  "tracking_tests", "FrameSelector", "planted bug 2: the selector ignores pitch and roll"),
 ("03-pose-jaw-side-flipped", "core/landmarks/head_pose.cpp",
  "const bool left_away = inner.yaw_deg > 0;", "const bool left_away = inner.yaw_deg < 0;",
  "landmark_tests", "HeadPose", "planted bug 3: the far jaw side flipped (HeadPose tests only, not JawHandling)"),
 ("04-codec-no-differences", "service/wire/position_codec.cpp",
  "      prev = q;\n      const size_t k = a * n + i;", "      const size_t k = a * n + i;",
  "service_tests", "PositionCodec", "INT16_DELTA encoder stores q instead of its difference"),
 ("05-codec-bytes-swapped", "service/wire/position_codec.cpp",
  "      raw[k] = static_cast<char>(diff & 0xff);\n      raw[positions.size() + k] = static_cast<char>(diff >> 8);",
  "      raw[k] = static_cast<char>(diff >> 8);\n      raw[positions.size() + k] = static_cast<char>(diff & 0xff);",
  "service_tests", "PositionCodec", "INT16_DELTA encoder writes the high bytes first"),
 ("06-codec-offset-dropped", "service/wire/position_codec.cpp",
  "    offset[a] = 0.5f * (lo + hi);", "    offset[a] = 0.f;",
  "service_tests", "PositionCodec", "INT16 / INT16_DELTA without the per-axis offset (clamps half the range)"),
 ("07-pose-turned-threshold", "core/landmarks/head_pose.h",
  "constexpr double kTurnedYawDeg = 30;", "constexpr double kTurnedYawDeg = 45;",
  "landmark_tests", "HeadPose", "a head counts as turned only beyond 45 degrees"),
 ("08-pose-chin-on-right-side", "core/landmarks/head_pose.cpp",
  "const bool left_side = i > 8, right_side = i < 8;", "const bool left_side = i > 8, right_side = i <= 8;",
  "landmark_tests", "HeadPose", "the chin (landmark 9) counted as right jaw, dropped when that side is away"),
 ("09-selector-pose-flat", "core/tracking/frame_selector.cpp",
  "  return d > params_.tolerance_deg ? 0 : 1 - d / params_.tolerance_deg;", "  return d > params_.tolerance_deg ? 0 : 1;",
  "tracking_tests", "FrameSelector", "the pose factor flat inside the tolerance (dropped term)"),
 ("10-selector-margin-sign", "core/tracking/frame_selector.cpp",
  "      if (kept && s <= kept->score + params_.margin) continue;", "      if (kept && s <= kept->score - params_.margin) continue;",
  "tracking_tests", "FrameSelector", "a slot takes frames slightly worse than the kept one (margin sign)"),
 ("11-selector-size-dropped", "core/tracking/frame_selector.cpp",
  "  return f.pose * f.pitch * f.roll * f.sharpness * f.size * f.eyes * f.mouth * f.stability;",
  "  return f.pose * f.pitch * f.roll * f.sharpness * f.eyes * f.mouth * f.stability;",
  "tracking_tests", "FrameSelector", "the score ignores the face size (dropped factor)"),
 ("12-selector-sharpness-half", "core/tracking/frame_selector.h",
  "  double sharpness_half = 10;", "  double sharpness_half = 1;",
  "tracking_tests", "FrameSelector", "sharpness saturates 10x earlier (constant change)"),
 ("13-blend-offset-not-halved", "core/shape/region_blend.cpp",
  "    for (int d = 0; d < 3; ++d) am[3 * i + d] += rep.offset[d] / 2;", "    for (int d = 0; d < 3; ++d) am[3 * i + d] += rep.offset[d];",
  "shape_tests", "Eq|SelfRetrieval|ShapeMethods", "region stitching moves the region by the whole offset (Eq. 4 halves it)"),
 ("14-blend-equal-weights", "core/shape/region_weights.cpp",
  "  for (double e : w.errors) w.weights.push_back((1.0 / e) / sum);", "  for (double e : w.errors) w.weights.push_back(1.0 / w.errors.size() + 0 * e / sum);",
  "shape_tests", "Eq|SelfRetrieval|ShapeMethods", "the matched heads blended with equal weights, not 1/error"),
 ("15-blend-single-match-sign", "core/shape/region_weights.cpp",
  "  if (k >= 2 && errors[order[1]] > p.single_match_ratio * errors[order[0]]) keep = 1;",
  "  if (k >= 2 && errors[order[1]] < p.single_match_ratio * errors[order[0]]) keep = 1;",
  "shape_tests", "Eq|SelfRetrieval|ShapeMethods", "the single-match rule inverted"),
 ("16-blend-transition-width", "core/shape/region_blend.cpp",
  "  return 1.013 - 1.019 / (1.0 + std::pow(delta / 0.264, 3.244));", "  return 1.013 - 1.019 / (1.0 + std::pow(delta / 0.5, 3.244));",
  "shape_tests", "Eq|SelfRetrieval|ShapeMethods", "the stitching transition twice as wide (Eq. 8 constant)"),
 ("17-texture-cosine-dropped", "core/texture/view_blend.cpp",
  "  float s = std::min((r - floor) * inv_range, 1.f);", "  float s = r > floor ? 1.f : 0.f;",
  "texture_tests", "ViewBlend|Visibility|ViewConsistency|TextureModes|TextureEvaluation", "views blended without their cosine weight"),
 ("18-texture-sharpening-dropped", "core/texture/view_blend.cpp",
  "          for (int p = 0; p < sharpness; ++p) b *= rel;", "          for (int p = 0; p < 0 * sharpness; ++p) b *= rel;",
  "texture_tests", "ViewBlend|Visibility|ViewConsistency|TextureModes|TextureEvaluation", "the view-blend sharpening dropped"),
 ("19-texture-pixel-weight-dropped", "core/texture/view_blend.cpp",
  "      w *= src.weight[iy * src.weight_step + ix];", "      w *= 0 * src.weight[iy * src.weight_step + ix] + 1;",
  "texture_tests", "ViewBlend|Visibility|ViewConsistency|TextureModes|TextureEvaluation", "silhouette / depth-edge falloff ignored"),
 ("20-session-reset-finishes", "service/session_controller.cpp",
  "SessionPtr SessionController::reset_live() {\n  std::lock_guard<std::mutex> lock(mutex_);\n  return live_id_.empty() ? nullptr : end_session_locked(true);",
  "SessionPtr SessionController::reset_live() {\n  std::lock_guard<std::mutex> lock(mutex_);\n  return live_id_.empty() ? nullptr : end_session_locked(false);",
  "e2e_tests", "SessionControl", "ResetSession finishes the session instead of discarding it"),
 ("21-session-finalise-discards", "service/session_controller.cpp",
  "SessionPtr SessionController::finalise_live() {\n  std::lock_guard<std::mutex> lock(mutex_);\n  return live_id_.empty() ? nullptr : end_session_locked(false);",
  "SessionPtr SessionController::finalise_live() {\n  std::lock_guard<std::mutex> lock(mutex_);\n  return live_id_.empty() ? nullptr : end_session_locked(true);",
  "e2e_tests", "SessionControl", "FinaliseSession discards the session"),
 ("22-session-never-starts", "service/session_controller.cpp",
  "    if (live_id_.empty()) {\n      start_session_locked();  // resets the selector for the new person",
  "    if (!live_id_.empty()) {\n      start_session_locked();  // resets the selector for the new person",
  "e2e_tests", "SessionControl", "a face that appears does not start a session (condition inverted)"),
 ("23-worker-texture-despite-newer-job", "service/reconstruction_worker.cpp",
  "      if (newer_job_waits && !job.finish) break;", "      (void)newer_job_waits;",
  "service_tests", "ReconstructionWorker", "the worker textures a shape although a newer job waits"),
 ("24-worker-finish-skips-texture", "service/reconstruction_worker.cpp",
  "      if (newer_job_waits && !job.finish) break;", "      if (newer_job_waits) break;",
  "service_tests", "ReconstructionWorker", "a finishing session loses its texture when the next person's job waits"),
 ("25-fill-tone-off", "core/texture/fill_tone.h",
  "  bool enabled = true;", "  bool enabled = false;",
  "texture_tests", "FillTone|SeamScore|Ciede2000", "the texture's fill no longer continues the photo's tone"),
]
out = os.path.join(root, 'scripts/mutants')
for f in os.listdir(out):
    if f.endswith('.patch'): os.remove(os.path.join(out, f))
for name, path, old, new, targets, tests, what in M:
    src = open(os.path.join(root, path)).read()
    if src.count(old) != 1:
        sys.exit(f"{name}: '{old[:40]}' found {src.count(old)} times in {path}")
    mut = src.replace(old, new)
    diff = difflib.unified_diff(src.splitlines(True), mut.splitlines(True), 'a/' + path, 'b/' + path, n=2)
    with open(os.path.join(out, name + '.patch'), 'w') as fh:
        fh.write(f"mutant: {what}\ntargets: {targets}\ntests: {tests}\n\n")
        fh.writelines(diff)
print(len(M), "patches")
