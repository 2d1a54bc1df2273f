#include "core/expression/live_expression.h"

#include "core/common/error.h"
#include "core/model/face_model.h"

namespace headcast {

LiveExpression::LiveExpression(const FaceModel& model, double focal_px, const MeshIctCorrespondence* mesh,
                               const ExpressionSolverParams& params)
    : solver_(model, params, mesh), neutral_(model.neutral()), focal_px_(focal_px) {}

void LiveExpression::set_identity(std::shared_ptr<const std::vector<float>> vertices_cm,
                                  std::optional<NeutralFrame> neutral) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_ = std::move(vertices_cm);
  pending_neutral_ = std::move(neutral);
  has_pending_ = true;
}

std::vector<float> LiveExpression::solve(const TrackedFace& face, cv::Size image_size) {
  std::shared_ptr<const std::vector<float>> identity;
  std::optional<NeutralFrame> neutral;
  bool change = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (has_pending_) {
      identity = std::move(pending_), neutral = std::move(pending_neutral_), change = true,
      has_pending_ = false;
      pending_neutral_.reset();
    }
  }
  try {
    if (change) {
      solver_.set_identity(identity ? *identity : neutral_);
      // A neutral frame the solver cannot use (a degenerate pose) leaves the shape as it is.
      if (neutral)
        solver_.calibrate_neutral(neutral->landmarks.points, neutral->pose,
                                  PoseIntrinsics::for_image(neutral->image_size, focal_px_),
                                  neutral->landmarks.mesh468);
    }
    if (!face.found) return {};
    return solver_.solve(face.landmarks.points, face.pose, PoseIntrinsics::for_image(image_size, focal_px_),
                         face.landmarks.mesh468)
        .weights;
  } catch (const Error&) {
    return {};
  }
}

}  // namespace headcast
