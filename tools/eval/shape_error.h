#pragma once
// The shape error that the tests, tools/shape_sweep and tools/method_eval report: the mean
// distance per vertex over the face (the "rest of face" region, the ICT narrow face area)
// between two shapes of the model's topology, in millimetres, in the model's frame.
#include <vector>

#include "core/model/mesh_regions.h"

namespace headcast {

double face_error_mm(const MeshRegions& regions, const std::vector<float>& shape, const float* truth);

inline double face_error_mm(const MeshRegions& regions, const std::vector<float>& shape,
                            const std::vector<float>& truth) {
  return face_error_mm(regions, shape, truth.data());
}

}  // namespace headcast
