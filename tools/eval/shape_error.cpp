#include "tools/eval/shape_error.h"

#include <cmath>

namespace headcast {

double face_error_mm(const MeshRegions& regions, const std::vector<float>& a, const float* b) {
  const std::vector<int>& face = regions.of(Region::kRest);
  double sum = 0;
  for (int v : face) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(double(a[3 * v + k]) - b[3 * v + k], 2);
    sum += std::sqrt(d2);
  }
  return 10.0 * sum / face.size();  // cm -> mm
}

}  // namespace headcast
