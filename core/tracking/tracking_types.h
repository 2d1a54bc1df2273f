#pragma once
// The vocabulary shared by tracking (core/tracking/face_tracker.h), frame selection
// (core/tracking/frame_selector.h) and their users (the CLI's `track`, the daemon).
// capture -> track -> select -> reconstruct -> publish: these types are the arrows
// between track, select and reconstruct.
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "core/landmarks/face_view.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/tracking/slot.h"

namespace headcast {

enum class TrackingState { kSearching, kTracking };
const char* tracking_state_name(TrackingState s);

// One frame's tracking result.
struct TrackedFace {
  TrackingState state = TrackingState::kSearching;
  bool found = false;         // a face was followed or detected in this frame
  bool detected = false;      // the detector ran in this frame (not just the tracker)
  FaceLandmarks landmarks;    // valid when found
  HeadPose pose;              // raw (unsmoothed) pose of this frame, valid when found
  HeadPose smoothed_pose;     // temporally smoothed pose (for display / live animation)
  PoseIntrinsics intrinsics;  // the camera both poses were estimated with
  double fit_quality = 0;     // 0..1: how well the 68 points fit (re-detect when low)
  uint64_t track_id = 0;      // changes whenever the tracker acquires a face anew (0: none yet)
  int64_t timestamp_us = 0;
  uint64_t sequence = 0;
};

// The factors of a frame's quality score, each in [0, 1] (frame_selector.h defines them).
struct FrameFactors {
  double pose = 0;       // yaw error to the slot's target
  double pitch = 0;      // |pitch|
  double roll = 0;       // |roll|
  double sharpness = 0;  // contrast-normalised variance of the Laplacian in the face box
  double size = 0;       // face height in pixels
  double eyes = 0;       // eye aspect ratio (landmarks 37-48)
  double mouth = 0;      // mouth aspect ratio (inner lips, landmarks 61-68): closed is 1
  double stability = 0;  // landmark speed since the previous frame (motion blur, jitter)
};

// The best frame of one slot so far: a view of the face (image, landmarks, camera) and
// why it was chosen.
struct SelectedFrame : FaceView {
  Slot slot = Slot::kFrontal;
  double score = 0;         // quality score, higher is better (frame_selector.h defines it)
  FrameFactors factors;     // what the score is made of
  int64_t timestamp_us = 0;
  uint64_t sequence = 0;
};

}  // namespace headcast
