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
  pending_ = Pending{std::move(vertices_cm), std::move(neutral)};
}

std::vector<float> LiveExpression::solve(const TrackedFace& face, cv::Size image_size) {
  std::optional<Pending> change;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    change.swap(pending_);
  }
  try {
    if (change) {
      solver_.set_identity(change->vertices_cm ? *change->vertices_cm : neutral_);
      // A neutral frame the solver cannot use (a degenerate pose) leaves the shape as it is.
      if (const auto& n = change->neutral)
        solver_.calibrate_neutral(n->landmarks.points, n->pose,
                                  PoseIntrinsics::for_image(n->image_size, focal_px_),
                                  n->landmarks.mesh468);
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
