#pragma once
// Live expression on the synthetic mouth-open clip (tools/mouth_open_clip.h), solved as the
// daemon solves it: each frame JPEG-encoded as in the clip's video, tracked with dlib
// (FaceTracker), and the 53 weights solved against an identity. Shared by
// tests/core/expression/mouth_open_clip_test.cpp and tools/expression_eval (docs/EVALUATION.md).
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace headcast {

class FaceModel;

struct MouthOpenJpegFrame {
  cv::Mat image;  // the rendered frame through JPEG at the clip video's quality
  double jaw_open = 0;
  int64_t timestamp_us = 0;
};

// Where jawOpen is among the model's expressions; throws Error if it has none.
int jaw_open_index(const FaceModel& model);

// The clip of one identity (sample_database_heads seed), through JPEG quality 85 (~1 s).
std::vector<MouthOpenJpegFrame> render_mouth_open_frames(const FaceModel& model,
                                                         uint64_t identity_seed);

// How to solve: against `identity` from the first frame, or (identity empty) as the daemon
// does after its first mesh: against the shape the default method reconstructs from frame
// `neutral_frame` (a closed-mouth frontal frame, as the frame selector's mouth factor picks;
// frame 7 lies in the clip's closed first second), calibrated on that frame unless
// `calibrate` is off. Frames before it are not solved then.
struct MouthOpenSolve {
  std::vector<float> identity;
  int neutral_frame = 7;
  bool calibrate = true;
};

struct MouthOpenSolved {
  double t_s = 0, true_jaw_open = 0;
  bool found = false, detected = false;
  std::vector<float> weights;  // 53 (FaceModel::expression_names order); empty without a face
};

// Needs dlib's model (default_landmark_model_path()); throws Error without it.
std::vector<MouthOpenSolved> solve_mouth_open_clip(const FaceModel& model,
                                                   const std::vector<MouthOpenJpegFrame>& frames,
                                                   const MouthOpenSolve& how = {});

// The figures the tests and docs/EVALUATION.md quote, against the clip's script (jawOpen as
// rendered, every other weight 0).
struct MouthOpenScore {
  double weight_error = 0;      // mean over solved frames of the 53 absolute differences
  double held_open_median = 0;  // jawOpen while the mouth is held open
  double held_open_min = 0;
  double closed_again_max = 0;  // jawOpen once closed again (after 0.3 s more)
  int held_open_frames = 0, closed_again_frames = 0, solved_frames = 0;
};
MouthOpenScore score_mouth_open_clip(const FaceModel& model,
                                     const std::vector<MouthOpenSolved>& frames);

}  // namespace headcast
