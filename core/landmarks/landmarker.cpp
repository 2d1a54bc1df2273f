// Built into headcast_dlib (core/CMakeLists.txt), beside the dlib detector it constructs;
// it includes no dlib header itself.
#include "core/landmarks/landmarker.h"

#include "core/common/error.h"

namespace headcast {

std::unique_ptr<LandmarkDetector> make_landmark_detector(Landmarker l,
                                                         const std::string& dlib_model_path) {
  if (l == Landmarker::kMesh) return make_mesh_landmark_detector();
  if (l == Landmarker::kHybrid) return make_hybrid_landmark_detector(dlib_model_path);
  return make_dlib_landmark_detector(dlib_model_path);
}

}  // namespace headcast
