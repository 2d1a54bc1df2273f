#pragma once
// The live-expression stage of a tracking loop: an ExpressionSolver whose identity follows
// the session's latest shape. The reconstruction thread hands a new shape over with
// set_identity() (it only swaps a pointer under a mutex, so it never waits on a solve);
// the tracking thread picks it up at its next solve(). Latest wins: a shape that is
// replaced before any solve used it is simply skipped.
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/expression/expression_solver.h"
#include "core/landmarks/landmark_detector.h"
#include "core/tracking/tracking_types.h"

namespace headcast {

class LiveExpression {
 public:
  // mesh: the 468-point correspondence (null: the 68 landmarks only). focal_px <= 0: the
  // image width, as the tracker's TrackerParams::focal_px.
  LiveExpression(const FaceModel& model, double focal_px, const MeshIctCorrespondence* mesh = nullptr,
                 const ExpressionSolverParams& params = {});

  // The frame a shape was made from (its frontal view), for the solver's neutral
  // calibration (ExpressionSolver::calibrate_neutral).
  struct NeutralFrame {
    FaceLandmarks landmarks;  // the 68 points, and mesh468 where the landmarker gives them
    HeadPose pose;            // the tracker's raw pose of that frame
    cv::Size image_size;
  };

  // Any thread. vertices_cm: V*3 (cm) or null for the model's neutral head (a new session
  // before its first mesh). neutral: the frame the shape was made from; the solves that
  // follow measure expressions from that face rather than from the bare shape, so the
  // landmarker's own bias on it is not read as an expression.
  void set_identity(std::shared_ptr<const std::vector<float>> vertices_cm,
                    std::optional<NeutralFrame> neutral = std::nullopt);

  // The tracking thread only. The 53 weights of a tracked face (found, with its raw pose),
  // or empty when there is no face or the solve failed (non-finite points, a degenerate
  // pose): a frame without expression, never an exception into the tracking loop.
  std::vector<float> solve(const TrackedFace& face, cv::Size image_size);

  const ExpressionSolver& solver() const { return solver_; }

 private:
  ExpressionSolver solver_;
  std::vector<float> neutral_;
  double focal_px_;
  std::mutex mutex_;
  // A shape handed over and not yet picked up by solve(), under mutex_.
  struct Pending {
    std::shared_ptr<const std::vector<float>> vertices_cm;  // null: the neutral head
    std::optional<NeutralFrame> neutral;
  };
  std::optional<Pending> pending_;
};

}  // namespace headcast
