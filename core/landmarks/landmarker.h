#pragma once
// The choice of landmarker: `dlib` (HOG detector + 68-point shape predictor,
// dlib_landmark_detector.cpp) or `mesh` (MediaPipe's BlazeFace + 468-point network,
// mesh_landmark_detector.cpp, with 68 iBUG points by mesh_ibug68.h). Both sit behind
// LandmarkDetector.
#include <memory>
#include <string>

#include "core/landmarks/landmark_detector.h"

namespace headcast {

enum class Landmarker { kDlib, kMesh };

// The default of every command and the daemon (docs/EVALUATION.md says why).
constexpr Landmarker kDefaultLandmarker = Landmarker::kDlib;

// "dlib" or "mesh"; throws Error naming the accepted values otherwise.
Landmarker parse_landmarker(const std::string& name);
const char* landmarker_name(Landmarker l);

// dlib_model_path: the shape predictor for `dlib` (empty: the default, see
// make_dlib_landmark_detector); ignored by `mesh`, which reads data/mediapipe/.
std::unique_ptr<LandmarkDetector> make_landmark_detector(Landmarker l,
                                                         const std::string& dlib_model_path = "");

// BlazeFace + the 468-point network from data/mediapipe/ (or the given directory holding
// face_detection_short_range.onnx and face_landmark.onnx). Throws Error if they are missing.
std::unique_ptr<LandmarkDetector> make_mesh_landmark_detector(const std::string& model_dir = "");

}  // namespace headcast
