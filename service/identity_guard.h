#pragma once
// One person per session. The kiosk's tracker follows "a face"; when one person leaves and
// the next steps in at once, it may follow the new face without a break. IdentityGuard
// holds the session's reference (its first frontal slot frame and the head fitted to that
// frame's landmarks alone) and compares other frames with it by what the photos show at
// the same places of that head (core/texture/view_consistency.h: skin chromaticity,
// colour pattern, shading-free grey pattern). SessionController uses its verdicts to keep
// slot frames of another person out of the avatar and to end the session when the person
// changed.
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks/landmark_detector.h"
#include "core/texture/texture_types.h"
#include "core/texture/view_consistency.h"

namespace headcast {
class FaceModel;
class LandmarkFitter;
}  // namespace headcast

namespace headcast::service {

class IdentityGuard {
 public:
  // focal_px as the tracker's (0: PoseIntrinsics::for_image's guess).
  IdentityGuard(const FaceModel& model, const LandmarkFitter& fitter, double focal_px = 0,
                ViewConsistencyParams params = {});

  void reset();  // a new session: no reference
  bool has_reference() const { return reference_.has_value(); }
  // The session's frontal frame (the image is shared, not copied: frames are immutable).
  void set_reference(const cv::Mat& image, const Landmarks2d& landmarks);
  // Compares a frame with the reference. nullopt without a reference or when the two
  // share too few surface points for a verdict. Throws Error on a malformed frame.
  std::optional<ViewConsistency> compare(const cv::Mat& image, const Landmarks2d& landmarks) const;

 private:
  TextureView view_of(const cv::Mat& image, const Landmarks2d& landmarks) const;

  const FaceModel& model_;
  const LandmarkFitter& fitter_;
  double focal_px_;
  ViewConsistencyParams params_;
  std::vector<float> mesh_;  // the head fitted to the reference's landmarks alone
  std::optional<TextureView> reference_;
};

}  // namespace headcast::service
