#pragma once
// Picks the best frame per slot (frontal, ~-30, ~+30 degrees yaw) from a tracked stream,
// for the daemon's incremental reconstruction. A stand-in with the shape of
// core/tracking's FrameSelector, kept until that one is in the tree.
//
// Score of a frame for a slot: face width in pixels (more pixels, better regions and
// texture) times a triangle falloff in |yaw - slot yaw| over the slot's window and in
// |pitch|, |roll| beyond a tolerance. A slot takes a frame only if it beats the slot's best by
// min_improvement: every accepted frame costs a reconstruction and a version on the wire,
// and consecutive video frames differ by noise.
#include <optional>

#include "core/avatar/incremental_avatar.h"

namespace headcast {

struct ViewSelectorParams {
  double side_yaw_deg = 30;
  double frontal_window_deg = 10, side_window_deg = 15;
  // Pitch and roll within the tolerance cost nothing (a person looking at a kiosk camera
  // is rarely level with it); beyond it the score falls to 0 over the window.
  double tilt_tolerance_deg = 8, tilt_window_deg = 15;
  double min_face_px = 80;
  double min_improvement = 0.10;  // relative score gain that replaces a slot's frame
};

class ViewSelector {
 public:
  explicit ViewSelector(const ViewSelectorParams& params = {}) : params_(params) {}

  // Offers a tracked frame (its image is copied only when a slot takes it). Returns the
  // slot it improved, if any.
  std::optional<AvatarSlot> offer(const cv::Mat& bgr, const FaceLandmarks& landmarks, const HeadPose& pose,
                                  int64_t timestamp_us, uint64_t sequence);
  // Score of a frame for a slot (0: not usable there).
  double score(AvatarSlot slot, const FaceLandmarks& landmarks, const HeadPose& pose) const;

  const AvatarSlots& slots() const { return slots_; }
  void reset() { slots_ = {}; }

 private:
  ViewSelectorParams params_;
  AvatarSlots slots_;
};

}  // namespace headcast
