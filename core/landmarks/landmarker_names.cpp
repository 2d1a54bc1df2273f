// The landmarkers' names, apart from landmarker.cpp (which constructs the dlib detector and
// so lives in headcast_dlib): the config parser checks a name without linking dlib.
#include "core/common/error.h"
#include "core/landmarks/landmarker.h"

namespace headcast {

Landmarker parse_landmarker(const std::string& name) {
  if (name == "dlib") return Landmarker::kDlib;
  if (name == "mesh") return Landmarker::kMesh;
  throw Error("unknown landmarker '" + name + "' (expected dlib or mesh)");
}

const char* landmarker_name(Landmarker l) { return l == Landmarker::kMesh ? "mesh" : "dlib"; }

}  // namespace headcast
