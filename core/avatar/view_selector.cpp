#include "core/avatar/view_selector.h"

#include <algorithm>
#include <cmath>

namespace headcast {
namespace {

double falloff(double error, double window) { return std::max(0.0, 1.0 - std::abs(error) / window); }

}  // namespace

double ViewSelector::score(AvatarSlot slot, const FaceLandmarks& f, const HeadPose& pose) const {
  if (f.box.width < params_.min_face_px) return 0;
  double target = 0, window = params_.frontal_window_deg;
  if (slot == AvatarSlot::kLeft) target = -params_.side_yaw_deg, window = params_.side_window_deg;
  if (slot == AvatarSlot::kRight) target = params_.side_yaw_deg, window = params_.side_window_deg;
  auto tilt = [&](double deg) {
    return falloff(std::max(0.0, std::abs(deg) - params_.tilt_tolerance_deg), params_.tilt_window_deg);
  };
  return f.box.width * falloff(pose.yaw_deg - target, window) * tilt(pose.pitch_deg) * tilt(pose.roll_deg);
}

std::optional<AvatarSlot> ViewSelector::offer(const cv::Mat& bgr, const FaceLandmarks& landmarks,
                                              const HeadPose& pose, int64_t timestamp_us, uint64_t sequence) {
  // The slots' windows do not overlap, so a frame can improve at most one of them.
  for (int s = 0; s < kNumAvatarSlots; ++s) {
    const auto slot = static_cast<AvatarSlot>(s);
    const double sc = score(slot, landmarks, pose);
    if (sc <= 0) continue;
    auto& best = slots_.best[s];
    if (best && sc <= best->score * (1 + params_.min_improvement)) return std::nullopt;
    best = AvatarView{bgr.clone(), landmarks, pose, sc, timestamp_us, sequence};
    ++slots_.revision[s];
    return slot;
  }
  return std::nullopt;
}

}  // namespace headcast
