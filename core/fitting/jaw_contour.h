#pragma once
// Contour correspondences for the jaw of a turned head ("landmark marching", Zhu et al.,
// CVPR 2015). A 2D detector puts the jaw points of the cheek turned away from the camera on
// the face's visible outline, which moves across the cheek as the head turns; fixed
// vertices cannot follow it. Each cheek landmark (iBUG 1-6 and 12-17) gets a horizontal
// line of candidate vertices, and in a given view it is matched to the candidate that lies
// outermost in the image: the occluding contour of the head at that pose and shape.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/landmarks/head_pose.h"

namespace headcast {

class FaceModel;

class JawContour {
 public:
  JawContour() = default;
  // The candidates and their identity (the first `modes`) and expression (the model's
  // indices `expressions`) deltas.
  JawContour(const FaceModel& model, int modes, const std::vector<int>& expressions);

  // The candidates of jaw landmark i (0-based): model vertices, the landmark's own vertex
  // first; empty for the chin (6-10) and outside 0-16.
  std::vector<int> candidates(int i) const;

  // Every candidate's position (3 per candidate, cm) for identity coefficients c and
  // expression weights w (w empty: neutral).
  Eigen::VectorXd positions(const Eigen::VectorXd& c, const Eigen::VectorXd& w) const;

  // The row (into positions() / basis() / expression_basis(), one row per 3) of landmark
  // i's outermost candidate at `pose`; -1 where it keeps its fixed vertex: the chin, and
  // the cheek turned towards the camera.
  int match(int i, const HeadPose& pose, const Eigen::VectorXd& positions) const;

  const Eigen::MatrixXd& basis() const { return basis_; }                  // (n*3) x modes
  const Eigen::MatrixXd& expression_basis() const { return expression_; }  // (n*3) x E

 private:
  std::array<std::vector<int>, 17> line_;  // rows of the candidates, per landmark
  std::array<bool, 17> left_{};            // the landmark is on the subject's left (+x)
  std::vector<int> vertices_;              // row -> model vertex
  Eigen::VectorXd neutral_;
  Eigen::MatrixXd basis_, expression_;
};

}  // namespace headcast
