#pragma once
// Picks the frames the reconstruction uses: the paper's three views, frontal (yaw 0), left
// (yaw -30: the camera sees the subject's left cheek) and right (yaw +30), each the best
// frame seen so far by one quality score.
//
// THE SCORE of a tracked frame for a slot is the product of eight factors in [0, 1]
// (so a frame must be good in every respect; one bad factor sinks it):
//   pose       1 - d / tolerance, d = |yaw - slot target|; a frame with d > tolerance is
//              not a candidate for the slot at all. Linear, not flat-topped, so that
//              being at the slot's angle outweighs the small differences of the other
//              factors between neighbouring frames of a turn.
//   pitch      max(0, 1 - (|pitch| / pitch_limit)^2): a tilted head hides the chin or
//              the forehead and foreshortens the regions the database compares.
//   roll       max(0, 1 - (|roll| / roll_limit)^2): in-plane, so the region cutting
//              undoes most of it; a softer limit than pitch.
//   sharpness  s / (s + sharpness_half), s = face_sharpness() (frame_quality.h):
//              out-of-focus and compressed frames lose texture and landmark accuracy.
//   size       ramp of the face height (landmarks' vertical extent) from min_face_px
//              (0) to full_face_px (1): the region images are ~100-200 px tall, a
//              smaller face is upsampled.
//   eyes       ramp of the eye aspect ratio from closed_ear (0) to open_ear (1): a
//              blink is a bad eye region and a bad texture (lids painted over the eyeballs).
//   mouth      ramp of the mouth aspect ratio from open_mar (0) down to closed_mar (1):
//              the texture and the neutral shape want the lips together; an open mouth
//              paints teeth and a dark gap onto the lips and drops the jaw.
//   stability  1 / (1 + (v / speed_half)^2), v = landmark speed since the previous frame
//              in face heights per second: motion blurs the frame and drags the points
//              behind the face. Without a previous frame of the same track within
//              max_gap_s, 0.5 (unknown, so a frame measured still wins).
// Only frames the tracker found with fit_quality >= min_fit_quality are candidates. A
// slot takes a new frame (and offer() reports it) only when its score beats the kept one
// by more than `margin`, so a long still hold does not copy every frame.
//
// The yaw used is the frame's RAW pose (TrackedFace::pose), never the smoothed one: the
// smoothed pose lags a turning head by a degree or two, and the frame kept must really be
// at the angle its score claims.
#include <array>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/tracking/tracking_types.h"

namespace headcast {

struct SelectorParams {
  std::array<double, kNumSlots> target_yaw_deg = {0, -30, 30};  // Slot order
  double tolerance_deg = 8;
  double pitch_limit_deg = 25, roll_limit_deg = 35;
  double sharpness_half = 10;
  double min_face_px = 60, full_face_px = 160;
  double closed_ear = 0.12, open_ear = 0.20;
  double closed_mar = 0.08, open_mar = 0.35;
  double speed_half = 0.5;  // face heights per second
  double max_gap_s = 0.25;
  double min_fit_quality = 0.5;
  double margin = 0.01;
};

class FrameSelector {
 public:
  // Throws Error for a non-positive tolerance or limits.
  explicit FrameSelector(const SelectorParams& params = {});

  // Considers one frame (the image the tracker saw) with its tracking result; call it for
  // every frame, found or not, so that the stability factor sees consecutive frames.
  // Returns the slots this frame improved, with the new best frame of each.
  std::vector<SelectedFrame> offer(const cv::Mat& frame, const TrackedFace& face);

  // The best frame of a slot so far, if any.
  const std::optional<SelectedFrame>& best(Slot slot) const { return best_[int(slot)]; }
  bool complete() const;  // all three slots filled
  void reset();

  // The factors of a frame for a slot (pose is 0 outside the tolerance); for tests and logs.
  FrameFactors factors(const cv::Mat& frame, const TrackedFace& face, Slot slot) const;
  static double score(const FrameFactors& f);

  const SelectorParams& params() const { return params_; }

 private:
  double pose_factor(double yaw_deg, Slot slot) const;
  double stability_factor(const TrackedFace& face) const;

  SelectorParams params_;
  std::array<std::optional<SelectedFrame>, kNumSlots> best_;
  // The previous frame's points, for the stability factor.
  bool have_previous_ = false;
  TrackedFace previous_;
};

}  // namespace headcast
