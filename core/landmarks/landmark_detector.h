#pragma once
// Face detection and the 68 iBUG landmarks behind a small interface, so that the
// landmark model can be swapped: the default one (dlib's shape_predictor_68, trained on
// iBUG 300-W) is not licensed for commercial use. This header deliberately does not
// include dlib; only core/landmarks/dlib_landmark_detector.cpp does.
//
// Coordinates are pixels with the origin at the top-left CORNER of the top-left pixel
// (its centre is (0.5, 0.5)), as in core/render/camera.h, so that a principal point at
// (width/2, height/2) is the image centre.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/model/landmarks2d.h"

namespace headcast {

struct FaceLandmarks {
  cv::Rect2f box;             // the face box the points were fitted in
  Landmarks2d points;         // iBUG / Multi-PIE order: index i = landmark i+1
  double detector_score = 0;  // detector confidence; 0 when fitted to a given box
  // Whether this is a face, in [0, 1]: dlib: the HOG detection score through a logistic
  // (0.5 at dlib's threshold), 0 (unknown) when fitted to a given box; mesh: the landmark
  // network's own face-presence probability.
  double confidence = 0;
  // The mesh landmarker's 468 points (x, y image pixels; z relative depth at the scale of
  // x, larger = further away; see face_mesh.h); empty for dlib.
  std::vector<cv::Point3f> mesh468;
  // Whether the jaw points (1-17) follow the face's visible outline when the head is
  // turned, as a 2D predictor trained on 300-W places them (dlib, and the hybrid's 68);
  // false where they are fixed places on the face (the mesh landmarker's face oval, exact
  // projections of model vertices). The shape fit matches outline points to the model's
  // occluding contour (LandmarkFitParams::turned_jaw) and fixed ones to fixed vertices.
  bool jaw_follows_outline = true;
};

// Implementations are not thread-safe: use one instance per thread (or one thread at a
// time per instance).
class LandmarkDetector {
 public:
  virtual ~LandmarkDetector() = default;
  // All faces in an 8-bit BGR or gray image, largest first. Throws Error for an empty
  // image or another pixel type.
  virtual std::vector<FaceLandmarks> detect(const cv::Mat& image) = 0;
  // The 68 points inside a given face box (the shape predictor only), for tracking.
  virtual FaceLandmarks fit(const cv::Mat& image, const cv::Rect2f& box) = 0;
  // Whether follow() tracks from the previous points themselves (the mesh landmarker:
  // MediaPipe's region of interest from the last frame's 468 points); otherwise a tracker
  // predicts a box and calls fit().
  virtual bool follows_own_roi() const { return false; }
  // The face in this frame, from the previous frame's result of this detector.
  virtual FaceLandmarks follow(const cv::Mat& image, const FaceLandmarks& previous) {
    return fit(image, previous.box);
  }
};

// dlib HOG frontal detector + 68-point shape predictor. model_path empty ->
// $HEADCAST_LANDMARK_MODEL or /usr/share/dlib/shape_predictor_68_face_landmarks.dat.
// Throws Error if the model is missing or corrupt.
std::unique_ptr<LandmarkDetector> make_dlib_landmark_detector(const std::string& model_path = "");

// dlib's own shape_predictor (loaded for this call, ~1 s) fitted to boxes of a BGR image:
// the reference that the packed predictor inside make_dlib_landmark_detector is tested
// against (its points must be the same). model_path as there.
std::vector<Landmarks2d> fit_with_dlibs_own_predictor(const cv::Mat& image,
                                                      const std::vector<cv::Rect2f>& boxes,
                                                      const std::string& model_path = "");

// The model path make_dlib_landmark_detector("") uses.
std::string default_landmark_model_path();

}  // namespace headcast
