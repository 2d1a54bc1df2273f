#pragma once
// Follows one face through a video: the 68 landmarks and the head pose on every frame,
// with the face detector (dlib HOG, ~19 ms at 640x480) run only when needed and the shape
// predictor (~1 ms) fitted from the previous frame's points otherwise.
//
// Per frame, while tracking:
//   1. box   = FaceBoxModel::box(previous points, previous pose): where the detector would
//              put its box (face_box.h); fit the 68 points in it. If the new points imply a
//              box that moved by more than refit_iou (fast motion), fit once more there.
//   2. pose  = estimate_face_pose(points), raw: from the 468 points where the landmarker
//              gives them (the mesh), else the 68; smoothed_pose = One-Euro of it.
//   3. fit_quality = min(appearance, pose):
//        appearance: normalised cross-correlation of the box's grey patch with the previous
//                    frame's (face_patch.h), mapped from [min_similarity, good_similarity]
//                    to [0, 1]. Catches a lost face: the predictor returns face-shaped
//                    points even on a bare wall, and the pose fits them.
//        pose:       the pose's RMS reprojection error relative to the box width, mapped
//                    from [good_rms, max_rms] to [1, 0]. Catches a broken fit.
//   4. Re-detect when fit_quality < min_fit_quality, or every redetect_interval frames as a
//      safety net against slow drift. A detection overlapping the tracked box (IoU >=
//      match_iou) re-anchors the track and recalibrates the box model; other faces are
//      ignored while the tracked one is good (the tracker stays with its subject). If the
//      fit is bad and no detection overlaps, the face is lost: the tracker starts over with
//      the best face of this frame (a cut) or searches.
// With a landmarker that follows its own region of interest (LandmarkDetector::
// follows_own_roi(): the mesh landmarker), step 1 is its follow() from the previous frame's
// points, the fit quality also takes its face presence, and there is no safety-net
// detection: BlazeFace runs only when the face is lost.
// While searching, every frame is a detection for the first search_full_rate frames, then
// every search_stride-th; of several faces the one with the largest
// sqrt(area) * (1 - 0.5 * distance from the image centre / half diagonal) wins.
//
// The detector runs on a copy scaled so that its short side is detect_short_side pixels
// (the points are then fitted at full resolution in the box scaled back): HOG costs in
// proportion to the pixels, and dlib's detector upsamples images whose short side is under
// 400 px (core/landmarks/dlib_landmark_detector.cpp), so 400 is the cheapest size that
// works. HOG needs faces of ~80 px there: 96 px at 640x480, 144 px at 1280x720.
//
// Not thread-safe: one tracker per video stream.
#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/tracking/face_box.h"
#include "core/tracking/one_euro_filter.h"
#include "core/tracking/tracking_types.h"

namespace headcast {

struct TrackerParams {
  // Focal length in pixels for the pose; <= 0: the image width (PoseIntrinsics::for_image).
  double focal_px = 0;
  // All 68 points: on the head-turn renders the mean |yaw error| is 1.9 deg against 3.0
  // for the default kDropFarSide, whose switch at |yaw| = 30 makes the estimate jump by up
  // to 9 degrees right at the +-30 degree slots (measured over 8 identities, yaw -40..40,
  // pitch +-5).
  JawHandling jaw = JawHandling::kAllPoints;
  int redetect_interval = 30;  // frames between safety-net detections while tracking
                               // (not for a landmarker that follows its own ROI)
  // A landmarker that reports face presence (mesh): mapped from [min, good] to [0, 1] and
  // part of fit_quality.
  double min_presence = 0.5, good_presence = 0.9;
  double min_fit_quality = 0.3;  // below: re-detect
  double match_iou = 0.3;        // a detection this close to the tracked box is the same face
  double refit_iou = 0.8;        // the fitted points' box this far from the fit box: fit again
  double min_similarity = 0.3, good_similarity = 0.7;  // appearance -> quality mapping
  double good_rms = 0.04, max_rms = 0.10;              // reprojection RMS / box width
  int detect_short_side = 400;  // detector input scale (see above); 0: full resolution
  // An empty view: the first search_full_rate frames of a search detect on every frame (a
  // face that just left or turned away, a cut); after that only every search_stride-th
  // frame does, and the others say "no face" at once. An empty booth then spends a third
  // of the detector's time (HOG: 19-39 ms a frame here), and its camera frames reach the
  // kiosk page without that wait (docs/PERFORMANCE.md); a face that walks in is found at
  // most search_stride - 1 frames later. search_stride 1: every frame.
  int search_full_rate = 15;
  int search_stride = 3;
  FaceBoxParams box;
  PoseSmootherParams smoothing;
};

// Counters for logs, tests and benchmarks.
struct TrackerStats {
  uint64_t frames = 0;
  uint64_t detections = 0;        // detector runs
  uint64_t lost = 0;              // tracks ended because the fit went bad
  uint64_t reanchored = 0;        // detections that matched the tracked face
  uint64_t refits = 0;            // second shape-predictor fits after fast motion
  uint64_t searches_skipped = 0;  // searching frames that ran no detector (search_stride)
};

class FaceTracker {
 public:
  // Throws Error if detector is null.
  FaceTracker(std::unique_ptr<LandmarkDetector> detector, const LandmarkModelPoints& model,
              const TrackerParams& params = {});

  // One frame (8-bit BGR or gray; frames of one stream must keep their size). Timestamps
  // drive the smoothing. Throws Error for an empty image or another pixel type.
  TrackedFace track(const cv::Mat& bgr, int64_t timestamp_us, uint64_t sequence);
  // Forgets the face (e.g. the source was switched).
  void reset();

  const TrackerStats& stats() const { return stats_; }
  const TrackerParams& params() const { return params_; }
  const FaceBoxModel& box_model() const { return box_model_; }

 private:
  struct Fit {
    FaceLandmarks landmarks;
    HeadPose pose;
    bool pose_ok = false;
    cv::Rect2f box;          // the box the points were fitted in
    cv::Rect2f implied_box;  // the detector-like box the fitted points imply (FaceBoxModel)
    cv::Mat patch;           // face_patch() of implied_box
  };

  cv::Mat checked(const cv::Mat& image);
  std::vector<FaceLandmarks> detect(const cv::Mat& image);
  Fit fit(const cv::Mat& image, const cv::Rect2f& box) const;
  // guess: the previous frame's pose while following (the dense pose's only start).
  Fit fitted(const cv::Mat& image, FaceLandmarks landmarks, const cv::Rect2f& box,
             const HeadPose* guess) const;
  Fit follow(const cv::Mat& image);
  Fit from_detection(const cv::Mat& image, const FaceLandmarks& detection);
  // confirmed: a detection just found the face, so its appearance needs no check.
  double quality(const Fit& f, bool confirmed) const;
  const FaceLandmarks* pick_new_face(const std::vector<FaceLandmarks>& faces) const;
  const FaceLandmarks* match(const std::vector<FaceLandmarks>& faces, const cv::Rect2f& box) const;
  void start(const cv::Mat& image, const FaceLandmarks& detection, TrackedFace& out);
  void publish(const Fit& f, double quality, TrackedFace& out);

  std::unique_ptr<LandmarkDetector> detector_;
  LandmarkModelPoints model_;
  TrackerParams params_;
  FaceBoxModel box_model_;
  PoseSmoother smoother_;
  PoseIntrinsics intrinsics_;
  cv::Size frame_size_;

  bool tracking_ = false;
  Fit last_;  // the tracked face's latest fit
  uint64_t track_id_ = 0;
  int frames_since_detection_ = 0;
  int64_t frames_searching_ = 0;  // this search's frames (64-bit: years of an empty booth)
  TrackerStats stats_;
};

}  // namespace headcast
