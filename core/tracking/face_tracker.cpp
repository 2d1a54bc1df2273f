#include "core/tracking/face_tracker.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/tracking/face_patch.h"

namespace headcast {
namespace {

// Below this the shape predictor has too few pixels to place 68 points.
constexpr float kMinBoxPx = 16;

double ramp(double v, double zero_at, double one_at) {
  return std::clamp((v - zero_at) / (one_at - zero_at), 0.0, 1.0);
}

cv::Rect2f scaled(const cv::Rect2f& r, double s) {
  return {float(r.x * s), float(r.y * s), float(r.width * s), float(r.height * s)};
}

}  // namespace

FaceTracker::FaceTracker(std::unique_ptr<LandmarkDetector> detector,
                         const LandmarkModelPoints& model, const TrackerParams& params)
    : detector_(std::move(detector)),
      model_(model),
      params_(params),
      box_model_(model, params.box),
      smoother_(params.smoothing) {
  if (!detector_) throw Error("face tracker: no landmark detector given");
}

void FaceTracker::reset() {
  tracking_ = false;
  last_ = {};
  frames_since_detection_ = 0;
  frames_searching_ = 0;
  box_model_.reset();
  smoother_.reset();
}

cv::Mat FaceTracker::checked(const cv::Mat& image) {
  if (image.empty()) throw Error("face tracker: empty frame");
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw Error("face tracker needs 8-bit gray, BGR or BGRA frames (got OpenCV type " +
                std::to_string(image.type()) + ")");
  if (image.size() != frame_size_) {
    // A new stream (or a camera that renegotiated): nothing of the old one applies.
    reset();
    frame_size_ = image.size();
    intrinsics_ = PoseIntrinsics::for_image(frame_size_, params_.focal_px);
  }
  if (image.channels() != 4) return image;
  cv::Mat bgr;  // converted once here rather than in every predictor call
  cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  return bgr;
}

std::vector<FaceLandmarks> FaceTracker::detect(const cv::Mat& image) {
  ++stats_.detections;
  frames_since_detection_ = 0;
  const int short_side = std::min(image.cols, image.rows);
  if (params_.detect_short_side <= 0 || short_side <= params_.detect_short_side)
    return detector_->detect(image);
  const double s = double(params_.detect_short_side) / short_side;
  cv::Mat small;
  cv::resize(image, small, {}, s, s, cv::INTER_AREA);
  std::vector<FaceLandmarks> faces = detector_->detect(small);
  // Boxes back to full resolution; the points are refitted there when a face is used.
  for (FaceLandmarks& f : faces) {
    f.box = scaled(f.box, 1 / s);
    for (cv::Point2f& p : f.points) p *= float(1 / s);
  }
  return faces;
}

FaceTracker::Fit FaceTracker::fit(const cv::Mat& image, const cv::Rect2f& box) const {
  Fit f;
  f.box = box;
  f.implied_box = box;
  const cv::Rect2f frame(0, 0, float(image.cols), float(image.rows));
  // A box that shrank to nothing or left the frame holds no face to fit.
  if (!(box.width >= kMinBoxPx && box.height >= kMinBoxPx) || (box & frame).area() <= 0) return f;
  return fitted(image, detector_->fit(image, box), box, nullptr);
}

FaceTracker::Fit FaceTracker::fitted(const cv::Mat& image, FaceLandmarks landmarks,
                                     const cv::Rect2f& box, const HeadPose* guess) const {
  Fit f;
  f.box = box;
  f.implied_box = box;
  f.landmarks = std::move(landmarks);
  try {
    f.pose = estimate_face_pose(f.landmarks, model_, intrinsics_, params_.jaw, guess);
    f.pose_ok = true;
  } catch (const Error&) {
    f.pose_ok = false;  // degenerate points: quality 0, the face is re-detected
  }
  f.implied_box = box_model_.box(f.landmarks.points, f.pose_ok ? &f.pose : nullptr, intrinsics_.fx);
  f.patch = face_patch(image, f.implied_box);
  return f;
}

FaceTracker::Fit FaceTracker::follow(const cv::Mat& image) {
  // The mesh landmarker follows from its own region of interest (the previous points).
  if (detector_->follows_own_roi() && !last_.landmarks.mesh468.empty())
    return fitted(image, detector_->follow(image, last_.landmarks), last_.implied_box,
                  last_.pose_ok ? &last_.pose : nullptr);
  Fit f = fit(image, last_.implied_box);
  // The face moved further than the predictor can follow from one box: once more from
  // where the points say it is now.
  if (f.pose_ok && iou(f.implied_box, f.box) < params_.refit_iou) {
    ++stats_.refits;
    f = fit(image, f.implied_box);
  }
  return f;
}

FaceTracker::Fit FaceTracker::from_detection(const cv::Mat& image, const FaceLandmarks& det) {
  Fit f = fit(image, det.box);
  f.landmarks.detector_score = det.detector_score;
  if (f.pose_ok) {
    box_model_.calibrate(det.box, f.landmarks.points, f.pose, intrinsics_.fx);
    f.implied_box = box_model_.box(f.landmarks.points, &f.pose, intrinsics_.fx);
    f.patch = face_patch(image, f.implied_box);
  }
  return f;
}

double FaceTracker::quality(const Fit& f, bool confirmed) const {
  if (!f.pose_ok) return 0;
  const double rms = f.pose.rms_reprojection_px / std::max(1.f, f.box.width);
  double q_pose = 1 - ramp(rms, params_.good_rms, params_.max_rms);
  // A landmarker that says whether it sees a face (the mesh network's presence) is heard.
  if (detector_->follows_own_roi())
    q_pose =
        std::min(q_pose, ramp(f.landmarks.confidence, params_.min_presence, params_.good_presence));
  if (confirmed) return q_pose;
  const double similarity = patch_similarity(f.patch, last_.patch);
  return std::min(q_pose, ramp(similarity, params_.min_similarity, params_.good_similarity));
}

const FaceLandmarks* FaceTracker::pick_new_face(const std::vector<FaceLandmarks>& faces) const {
  const cv::Point2f centre(0.5f * frame_size_.width, 0.5f * frame_size_.height);
  const double half_diagonal = std::hypot(centre.x, centre.y);
  const FaceLandmarks* best = nullptr;
  double best_score = 0;
  for (const FaceLandmarks& f : faces) {
    const cv::Point2f c(f.box.x + f.box.width / 2, f.box.y + f.box.height / 2);
    const double off_centre = std::min(1.0, cv::norm(c - centre) / half_diagonal);
    const double score = std::sqrt(f.box.area()) * (1 - 0.5 * off_centre);
    if (score > best_score) best = &f, best_score = score;
  }
  return best;
}

const FaceLandmarks* FaceTracker::match(const std::vector<FaceLandmarks>& faces,
                                        const cv::Rect2f& box) const {
  const FaceLandmarks* best = nullptr;
  double best_iou = params_.match_iou;
  for (const FaceLandmarks& f : faces) {
    const double o = iou(f.box, box);
    if (o >= best_iou) best = &f, best_iou = o;
  }
  return best;
}

void FaceTracker::start(const cv::Mat& image, const FaceLandmarks& detection, TrackedFace& out) {
  smoother_.reset();
  const Fit f = from_detection(image, detection);
  const double q = quality(f, true);
  if (q <= 0) return;  // a detection whose points make no pose: keep searching
  tracking_ = true;
  frames_searching_ = 0;
  ++track_id_;
  publish(f, q, out);
}

void FaceTracker::publish(const Fit& f, double q, TrackedFace& out) {
  last_ = f;
  out.state = TrackingState::kTracking;
  out.found = true;
  out.landmarks = f.landmarks;
  out.pose = f.pose;
  out.smoothed_pose = smoother_.smooth(f.pose, out.timestamp_us);
  out.fit_quality = q;
  out.track_id = track_id_;
}

TrackedFace FaceTracker::track(const cv::Mat& frame, int64_t timestamp_us, uint64_t sequence) {
  const cv::Mat image = checked(frame);
  ++stats_.frames;
  TrackedFace out;
  out.timestamp_us = timestamp_us;
  out.sequence = sequence;
  out.intrinsics = intrinsics_;

  if (!tracking_) {
    // A long search detects on every search_stride-th frame only (TrackerParams).
    const int64_t n = ++frames_searching_;
    if (n > params_.search_full_rate && params_.search_stride > 1 &&
        (n - params_.search_full_rate) % params_.search_stride != 0) {
      ++stats_.searches_skipped;
      return out;
    }
    const std::vector<FaceLandmarks> faces = detect(image);
    out.detected = true;
    if (const FaceLandmarks* best = pick_new_face(faces)) start(image, *best, out);
    return out;
  }

  Fit f = follow(image);
  double q = quality(f, false);
  ++frames_since_detection_;
  // The safety net is for box-predicted fits that drift; a landmarker following its own
  // ROI re-detects only when the face is lost.
  const bool safety_net =
      !detector_->follows_own_roi() && frames_since_detection_ >= params_.redetect_interval;
  if (q < params_.min_fit_quality || safety_net) {
    const std::vector<FaceLandmarks> faces = detect(image);
    out.detected = true;
    if (const FaceLandmarks* same = match(faces, f.implied_box)) {
      const Fit anchored = from_detection(image, *same);
      if (anchored.pose_ok) {
        f = anchored;
        q = quality(f, true);
        ++stats_.reanchored;
      }
    } else if (q < params_.min_fit_quality) {
      // Lost (a cut, the subject left, an occlusion): start over with whoever is in view.
      ++stats_.lost;
      tracking_ = false;
      frames_searching_ = 0;  // a fresh search: every frame detects for a while
      if (const FaceLandmarks* best = pick_new_face(faces)) start(image, *best, out);
      return out;
    }
    // else: the safety-net detection did not see the face (e.g. turned beyond the
    // detector's range) but the fit is good: keep following it.
  }
  publish(f, q, out);
  return out;
}

}  // namespace headcast
