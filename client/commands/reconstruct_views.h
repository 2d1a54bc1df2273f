#pragma once
// The input views of `headcast reconstruct`: photos (--frontal, --left, --right) or the
// frames a video's tracker and frame selector pick (--video), each with its landmarks
// and estimated pose. The estimated yaw is trusted over the user's labels.
#include <optional>
#include <string>
#include <vector>

#include "core/fitting/landmark_fit.h"
#include "core/landmarks/face_view.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/texture/texture_types.h"

namespace headcast::cli {

// A photo or a video's selected frame: its image, landmarks and camera (--focal, else
// PoseIntrinsics::for_image's guess), with the pose estimated through that camera.
struct InputView : FaceView {
  std::string name;  // file name, or "video frame N"
};

struct InputViews {
  InputView frontal;
  std::optional<InputView> left, right;  // left: yaw ~ -30 (subject's left cheek seen)
};

struct ViewOptions {
  std::string frontal, left, right, video, landmark_model;
  std::string landmarker = landmarker_name(kDefaultLandmarker);  // core/landmarks/landmarker.h
  int min_face_px = 80;
  double side_yaw_deg = 30, side_tolerance_deg = 15;  // side views outside this are dropped
  double focal_px = 0;  // --focal (0: the guess of PoseIntrinsics::for_image)
};

// Reads, detects and checks the views. Throws Error when there is no usable frontal view;
// unusable or swapped side views are reported on stderr and dropped or swapped.
InputViews load_views(const ViewOptions& options);

// Drops the side views that show another person than the frontal view, with a warning
// that names the file and the score: their colours and shading-free grey pattern do not
// match the frontal view's at the points of the head that both see
// (core/texture/view_consistency.h). The head: the identity fitted to the frontal
// view's landmarks alone, so that no side view shapes the head it is judged by. Call
// before the shape is made, which uses the side views.
void drop_other_people(InputViews& views, const LandmarkFitter& fitter, const FaceModel& model);

// frontal, then left and right where given: the order the avatar builder expects.
std::vector<FaceView> face_views(const InputViews& views);

}  // namespace headcast::cli
