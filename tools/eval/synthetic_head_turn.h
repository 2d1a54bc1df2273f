#pragma once
// A synthetic test subject for tracking and frame selection: an ICT head (not one of the
// database heads by default) rendered turning in front of a camera with the exact pose and
// landmarks of every frame known. tools/make_head_turn_video writes it as the bundled
// sample video; the tracking tests and benchmark render it in memory. Only rendering lives
// here: core/ writes no videos.
//
// The script: a frontal hold, then one smooth sweep yaw 0 -> -max -> +max -> 0
// (yaw = -max * sin(2 pi u), so the head slows down at the extremes, as people do), with
// a pitch wobble of +-pitch_wobble over the sweep. Roll stays 0.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/render/head_render.h"

namespace headcast {

class FaceModel;

struct HeadTurnScript {
  double fps = 15;
  double hold_s = 1.0;             // frontal, still
  double sweep_s = 9.0;            // 0 -> -max -> +max -> 0
  double max_yaw_deg = 40;
  double pitch_wobble_deg = 5;     // amplitude
  double pitch_period_s = 3.0;

  int num_frames() const;
  // Pose at time t (seconds from the first frame).
  HeadRotation pose_at(double t_s) const;
};

struct HeadTurnFrame {
  int index = 0;
  int64_t timestamp_us = 0;
  HeadRotation rotation;
};

std::vector<HeadTurnFrame> head_turn_frames(const HeadTurnScript& script);

// Renders a head at a given rotation. The camera's focal length equals the image width
// (about 53 degrees horizontally), the default of PoseIntrinsics::for_image, so that pose
// estimation without calibration sees the intrinsics the frames were made with.
struct SubjectSetup {
  int width = 640, height = 480;
  double distance_cm = 50;                    // face ~180 px tall at 640x480
  uint64_t identity_seed = 4242;              // sample_database_heads(model, 1, seed)
  cv::Vec3b background{120, 110, 90};         // BGR: a muted blue-grey wall
  // Where the face centre lands in the image, in pixels from the image centre (moves the
  // principal point: the head stays on the camera's axis, the image shifts).
  cv::Point2d image_offset{0, 0};
};

class SyntheticSubject {
 public:
  SyntheticSubject(const FaceModel& model, const SubjectSetup& setup);
  // The frame (BGR, setup size) and the exact projections of the 68 landmark vertices.
  HeadRender render(const HeadRotation& rotation) const;
  const SubjectSetup& setup() const { return setup_; }
  double focal_px() const { return setup_.width; }

 private:
  const FaceModel& model_;
  SubjectSetup setup_;
  std::vector<float> vertices_;
  std::vector<uint8_t> mask_;
  // The eyeballs carry an iris (core/texture/skin_texture.h, make_eye_texture); the rest of
  // the head stays untextured grey. With plain grey eyeballs dlib's eye points, and with
  // them the yaw, were a few degrees off at +-30 (docs/PERFORMANCE.md, tracking).
  cv::Mat eye_texture_;
  std::vector<float> uv_;  // the model's UVs, all but the eyeballs' moved out of tile 0
};

}  // namespace headcast
