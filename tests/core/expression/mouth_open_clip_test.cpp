// Live expression on rendered frames, through the real tracker: the synthetic clip whose
// mouth opens (tools/mouth_open_clip.h, also written by tools/make_mouth_open_video for the
// browser test) is JPEG-encoded as in its video, tracked with dlib (FaceTracker, as in the
// daemon) and solved frame by frame. The C++ side of issue 12's browser check: jawOpen
// above 0.5 while the mouth is held open, below 0.2 once it has closed again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "tools/mouth_open_clip.h"
#include "tools/mouth_open_solve.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

// The bundled identity's clip, rendered once for the tests that use it (~1 s).
const std::vector<MouthOpenJpegFrame>& clip_frames() {
  static const std::vector<MouthOpenJpegFrame> frames =
      render_mouth_open_frames(model(), MouthOpenSetup{}.identity_seed);
  return frames;
}

// While held open: at least 90 % of the frames (and the median) above 0.5, none below
// 0.35. The tracker's safety-net re-detection (every 30 frames) refits the points in a new
// box, and on that one frame dlib's lips close a little: it solved as 0.41-0.44 when this
// was written. Closed: every frame below 0.2.
void expect_open_then_closed(const std::vector<MouthOpenSolved>& frames) {
  const MouthOpenScript script;
  const int jaw = jaw_open_index(model());
  std::vector<float> open;
  int closed = 0;
  for (const MouthOpenSolved& s : frames) {
    const bool checked =
        script.held_open(s.t_s) || s.t_s < script.closed_s || script.closed_after(s.t_s, 0.3);
    if (checked) {
      ASSERT_TRUE(s.found) << "t " << s.t_s;
    }
    if (!s.found) continue;
    const float w = s.weights[jaw];
    std::printf("[ clip     ] t %.2f s  jawOpen true %.2f  solved %.2f%s\n", s.t_s, s.true_jaw_open,
                w, s.detected ? "  (detection)" : "");
    if (script.held_open(s.t_s)) {
      open.push_back(w);
      EXPECT_GT(w, 0.35f) << "mouth held open, t " << s.t_s;
    }
    if (s.t_s < script.closed_s || script.closed_after(s.t_s, 0.3)) {
      ++closed;
      EXPECT_LT(w, 0.2f) << "mouth closed, t " << s.t_s;
    }
  }
  ASSERT_GE(open.size(), 15u);
  EXPECT_GE(closed, 25);
  const auto above = std::count_if(open.begin(), open.end(), [](float w) { return w > 0.5f; });
  EXPECT_GE(above, static_cast<long>(0.9 * open.size())) << "held-open frames above 0.5";
  std::sort(open.begin(), open.end());
  EXPECT_GT(open[open.size() / 2], 0.5f) << "median while held open";
}

bool have_dlib_model() { return std::filesystem::exists(default_landmark_model_path()); }

MouthOpenSolve against(std::vector<float> identity) {
  MouthOpenSolve how;
  how.identity = std::move(identity);
  return how;
}

TEST(MouthOpenClip, JawOpenRisesWhileOpenAndFallsAfterAgainstTheSubjectsIdentity) {
  if (!have_dlib_model()) GTEST_SKIP() << "no dlib model at " << default_landmark_model_path();
  expect_open_then_closed(
      solve_mouth_open_clip(model(), clip_frames(), against(MouthOpenClip(model()).identity())));
}

// Before the first mesh the daemon solves against the model's neutral head.
TEST(MouthOpenClip, JawOpenRisesWhileOpenAndFallsAfterAgainstTheNeutralHead) {
  if (!have_dlib_model()) GTEST_SKIP() << "no dlib model at " << default_landmark_model_path();
  expect_open_then_closed(
      solve_mouth_open_clip(model(), clip_frames(), against(model().neutral())));
}

// After it, against the shape reconstructed from the frontal frame, calibrated on that frame.
TEST(MouthOpenClip, JawOpenRisesWhileOpenAndFallsAfterAgainstTheReconstructedShape) {
  if (!have_dlib_model()) GTEST_SKIP() << "no dlib model at " << default_landmark_model_path();
  expect_open_then_closed(solve_mouth_open_clip(model(), clip_frames()));
}

// All 53 weights against the script's (jawOpen as rendered, every other 0) on four other
// identities (the tuning half of docs/EVALUATION.md's; tools/expression_eval prints both),
// as the daemon solves after its first mesh. Measured when written: a mean error of
// 2.1-2.7 per frame calibrated on the frontal frame, 5.9-11.5 without the calibration (the
// neutral face read as mouthLeft + mouthRight, mouthFrown, noseSneer around 0.5 each).
TEST(MouthOpenClip, AllWeightsFollowTheScriptOnOtherIdentities) {
  if (!have_dlib_model()) GTEST_SKIP() << "no dlib model at " << default_landmark_model_path();
  for (uint64_t seed : {11, 12, 13, 14}) {
    const MouthOpenScore s = score_mouth_open_clip(
        model(), solve_mouth_open_clip(model(), render_mouth_open_frames(model(), seed)));
    std::printf("[ clip     ] identity %llu: mean error of the 53 weights %.2f per frame\n",
                static_cast<unsigned long long>(seed), s.weight_error);
    ASSERT_GT(s.solved_frames, 50) << "identity " << seed;
    EXPECT_LT(s.weight_error, 4.0) << "identity " << seed;
  }
}

}  // namespace
}  // namespace headcast
