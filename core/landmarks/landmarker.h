#pragma once
// The choice of landmarker: `dlib` (HOG detector + 68-point shape predictor,
// dlib_landmark_detector.cpp), `mesh` (MediaPipe's BlazeFace + 468-point network,
// mesh_landmark_detector.cpp, with 68 iBUG points by mesh_ibug68.h) or `hybrid` (the mesh
// for the face and its 468 points, dlib's predictor for the 68:
// hybrid_landmark_detector.cpp). All sit behind LandmarkDetector.
#include <memory>
#include <string>
#include <vector>

#include "core/landmarks/landmark_detector.h"

namespace headcast {

enum class Landmarker { kDlib, kMesh, kHybrid };

// The default of every command and the daemon (docs/EVALUATION.md says why).
constexpr Landmarker kDefaultLandmarker = Landmarker::kHybrid;

// "dlib", "mesh" or "hybrid"; throws Error naming the accepted values otherwise.
Landmarker parse_landmarker(const std::string& name);
const char* landmarker_name(Landmarker l);
// {"dlib", "mesh", "hybrid"}, and one line saying what each is, for the commands' help.
std::vector<std::string> landmarker_names();
const char* landmarker_help();

// dlib_model_path: the shape predictor for `dlib` (empty: the default, see
// make_dlib_landmark_detector); ignored by `mesh`, which reads data/mediapipe/.
std::unique_ptr<LandmarkDetector> make_landmark_detector(Landmarker l,
                                                         const std::string& dlib_model_path = "");

// The mesh landmarker for the face, its 468 points and its tracking, with dlib's 68 points
// in a dlib-like box (hybrid_landmark_detector.cpp). Throws Error if a model is missing.
std::unique_ptr<LandmarkDetector> make_hybrid_landmark_detector(
    const std::string& dlib_model_path = "");

// BlazeFace + the 468-point network from data/mediapipe/ (or the given directory holding
// face_detection_short_range.onnx and face_landmark.onnx). Throws Error if they are missing.
std::unique_ptr<LandmarkDetector> make_mesh_landmark_detector(const std::string& model_dir = "");

}  // namespace headcast
