#include "service/identity_guard.h"

#include "core/fitting/landmark_fit.h"
#include "core/landmarks/head_pose.h"
#include "core/model/face_model.h"
#include "core/avatar/avatar_builder.h"

namespace headcast::service {

IdentityGuard::IdentityGuard(const FaceModel& model, const LandmarkFitter& fitter, double focal_px,
                             ViewConsistencyParams params)
    : model_(model), fitter_(fitter), focal_px_(focal_px), params_(params) {}

void IdentityGuard::reset() {
  reference_.reset();
  mesh_.clear();
}

TextureView IdentityGuard::view_of(const cv::Mat& image, const Landmarks2d& landmarks) const {
  return texture_view(FaceView::of_points(image, landmarks, PoseIntrinsics::for_image(image.size(), focal_px_)), mesh_,
                      model_);
}

void IdentityGuard::set_reference(const cv::Mat& image, const Landmarks2d& landmarks) {
  // The head is fitted to the reference's landmarks alone: no other frame shapes the head
  // it is judged by (as headcast reconstruct's drop_other_people does).
  const FaceView fit = FaceView::of_points(image, landmarks, PoseIntrinsics::for_image(image.size(), focal_px_));
  mesh_ = fitter_.shape(fitter_.fit({fit}, {}).coeffs);
  reference_ = view_of(image, landmarks);
}

std::optional<ViewConsistency> IdentityGuard::compare(const cv::Mat& image,
                                                      const Landmarks2d& landmarks) const {
  if (!reference_) return std::nullopt;
  const ViewConsistency c =
      compare_views(model_, mesh_, *reference_, view_of(image, landmarks), params_);
  if (c.points < params_.min_points) return std::nullopt;
  return c;
}

}  // namespace headcast::service
