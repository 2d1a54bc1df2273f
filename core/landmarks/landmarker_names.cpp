// The landmarkers' names, apart from landmarker.cpp (which constructs the dlib detector and
// so lives in headcast_dlib): the config parser checks a name without linking dlib.
#include "core/common/error.h"
#include "core/landmarks/landmarker.h"

namespace headcast {

Landmarker parse_landmarker(const std::string& name) {
  if (name == "dlib") return Landmarker::kDlib;
  if (name == "mesh") return Landmarker::kMesh;
  if (name == "hybrid") return Landmarker::kHybrid;
  throw Error("unknown landmarker '" + name + "' (expected dlib, mesh or hybrid)");
}

const char* landmarker_name(Landmarker l) {
  return l == Landmarker::kMesh ? "mesh" : l == Landmarker::kHybrid ? "hybrid" : "dlib";
}

std::vector<std::string> landmarker_names() { return {"dlib", "mesh", "hybrid"}; }

const char* landmarker_help() {
  return "Landmarker: dlib (HOG detector + 68-point shape predictor), mesh (MediaPipe's BlazeFace "
         "+ "
         "468-point network, data/mediapipe/; its 68 points mapped from the 468) or hybrid (the "
         "mesh "
         "finds and follows the face and gives the 468 points and the pose; dlib's predictor the "
         "68)";
}

}  // namespace headcast
