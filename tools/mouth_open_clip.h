#pragma once
// A synthetic clip whose mouth opens and closes again, for live expression: an ICT head
// (the identity of the bundled head-turn sample, seed 4242), frontal, rendered like
// tools/eval/synthetic_head_turn.h (grey Lambert, irises on the eyeballs), with a known
// jawOpen weight per frame. Used in memory by tests/core/expression/mouth_open_clip_test.cpp and
// written as a video + JSON sidecar by tools/make_mouth_open_video for the browser test of
// issue 12 (the page's jawOpen must rise above 0.5 while the mouth is open, and fall
// below 0.2 after). Test and tool code: core/ renders no clips.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace headcast {

class FaceModel;

struct MouthOpenScript {
  double fps = 15;
  double closed_s = 1.0;   // mouth closed at the start
  double ramp_s = 0.4;     // opening, and closing again (smooth: a raised cosine)
  double open_s = 1.2;     // held open
  double after_s = 1.6;    // closed again at the end
  double open_weight = 1.0;  // jawOpen while open: wide open (dlib places the lips of an
                             // opening mouth short of it; 0.8 solved as ~0.5)

  int num_frames() const;
  double jaw_open_at(double t_s) const;
  // Whether t lies in the held-open part, or in the closed end (after `settle_s` more).
  bool held_open(double t_s) const;
  bool closed_after(double t_s, double settle_s) const;
};

struct MouthOpenSetup {
  int width = 640, height = 480;
  double distance_cm = 50;             // face ~180 px tall at 640x480
  uint64_t identity_seed = 4242;       // sample_database_heads(model, 1, seed)
  cv::Vec3b background{120, 110, 90};  // BGR
};

struct MouthOpenFrame {
  cv::Mat image;            // BGR
  double jaw_open = 0;      // the weight it was rendered with
  int64_t timestamp_us = 0;
};

class MouthOpenClip {
 public:
  MouthOpenClip(const FaceModel& model, const MouthOpenSetup& setup = {}, const MouthOpenScript& script = {});
  int num_frames() const { return script_.num_frames(); }
  MouthOpenFrame frame(int index) const;
  // The identity it renders (V*3, cm, no expression) and the focal length (= width).
  const std::vector<float>& identity() const { return identity_; }
  double focal_px() const { return setup_.width; }
  const MouthOpenScript& script() const { return script_; }

 private:
  const FaceModel& model_;
  MouthOpenSetup setup_;
  MouthOpenScript script_;
  std::vector<float> identity_;
  std::vector<uint8_t> mask_;
  cv::Mat eye_texture_;
  std::vector<float> uv_;
  int jaw_open_ = -1;
};

}  // namespace headcast
