#include "core/tracking/frame_selector.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/tracking/frame_quality.h"

namespace headcast {
namespace {

double ramp(double v, double zero_at, double one_at) {
  return std::clamp((v - zero_at) / (one_at - zero_at), 0.0, 1.0);
}

double bell(double v, double limit) { return std::max(0.0, 1 - (v / limit) * (v / limit)); }

}  // namespace

FrameSelector::FrameSelector(const SelectorParams& p) : params_(p) {
  if (!(p.tolerance_deg > 0) || !(p.pitch_limit_deg > 0) || !(p.roll_limit_deg > 0) ||
      !(p.sharpness_half > 0) || !(p.full_face_px > p.min_face_px) ||
      !(p.open_ear > p.closed_ear) || !(p.open_mar > p.closed_mar) || !(p.speed_half > 0))
    throw Error("frame selector: tolerance, limits and ramps must be positive and increasing");
}

void FrameSelector::reset() {
  for (auto& b : best_) b.reset();
  have_previous_ = false;
}

bool FrameSelector::complete() const {
  return std::all_of(best_.begin(), best_.end(), [](const auto& b) { return b.has_value(); });
}

double FrameSelector::pose_factor(double yaw, Slot slot) const {
  const double d = std::abs(yaw - params_.target_yaw_deg[int(slot)]);
  return d > params_.tolerance_deg ? 0 : 1 - d / params_.tolerance_deg;
}

double FrameSelector::stability_factor(const TrackedFace& face) const {
  const double dt = (face.timestamp_us - previous_.timestamp_us) * 1e-6;
  if (!have_previous_ || !previous_.found || previous_.track_id != face.track_id || !(dt > 0) ||
      dt > params_.max_gap_s)
    return 0.5;
  const double v = landmark_speed(face.landmarks.points, previous_.landmarks.points, dt);
  return 1 / (1 + (v / params_.speed_half) * (v / params_.speed_half));
}

FrameFactors FrameSelector::factors(const cv::Mat& frame, const TrackedFace& face, Slot slot) const {
  FrameFactors f;
  f.pose = pose_factor(face.pose.yaw_deg, slot);
  f.pitch = bell(std::abs(face.pose.pitch_deg), params_.pitch_limit_deg);
  f.roll = bell(std::abs(face.pose.roll_deg), params_.roll_limit_deg);
  const double s = face_sharpness(frame, face.landmarks.box);
  f.sharpness = s / (s + params_.sharpness_half);
  f.size = ramp(face_height(face.landmarks.points), params_.min_face_px, params_.full_face_px);
  f.eyes = ramp(eye_aspect_ratio(face.landmarks.points), params_.closed_ear, params_.open_ear);
  f.mouth = ramp(mouth_aspect_ratio(face.landmarks.points), params_.open_mar, params_.closed_mar);
  f.stability = stability_factor(face);
  return f;
}

double FrameSelector::score(const FrameFactors& f) {
  return f.pose * f.pitch * f.roll * f.sharpness * f.size * f.eyes * f.mouth * f.stability;
}

std::vector<SelectedFrame> FrameSelector::offer(const cv::Mat& frame, const TrackedFace& face) {
  std::vector<SelectedFrame> events;
  if (face.found && face.fit_quality >= params_.min_fit_quality) {
    cv::Mat copy;  // one owned copy, shared by every slot this frame improves
    for (int i = 0; i < kNumSlots; ++i) {
      const Slot slot = Slot(i);
      if (pose_factor(face.pose.yaw_deg, slot) <= 0) continue;  // skips the image work
      const FrameFactors f = factors(frame, face, slot);
      const double s = score(f);
      std::optional<SelectedFrame>& kept = best_[i];
      if (kept && s <= kept->score + params_.margin) continue;
      if (copy.empty()) copy = frame.clone();
      SelectedFrame sel;
      sel.slot = slot;
      sel.image = copy;
      sel.landmarks = face.landmarks;
      sel.pose = face.pose;
      // A TrackedFace made by hand (tests) has no camera: the tracker's default one.
      sel.intrinsics = face.intrinsics.fx > 0 ? face.intrinsics : PoseIntrinsics::for_image(frame.size());
      sel.score = s;
      sel.factors = f;
      sel.timestamp_us = face.timestamp_us;
      sel.sequence = face.sequence;
      kept = sel;
      events.push_back(std::move(sel));
    }
  }
  previous_ = face;
  have_previous_ = true;
  return events;
}

}  // namespace headcast
