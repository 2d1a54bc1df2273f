#include "core/shape/region_blend.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace headcast {

std::vector<float> blend_heads(const float* heads, int vertices_per_head, const RegionWeights& w) {
  const size_t n3 = static_cast<size_t>(vertices_per_head) * 3;
  std::vector<float> out(n3, 0.f);
  for (size_t k = 0; k < w.heads.size(); ++k) {
    const float* m = heads + static_cast<size_t>(w.heads[k]) * n3;
    const float wk = static_cast<float>(w.weights[k]);
    for (size_t i = 0; i < n3; ++i) out[i] += wk * m[i];
  }
  return out;
}

double transition_weight(double delta) {
  return 1.013 - 1.019 / (1.0 + std::pow(delta / 0.264, 3.244));
}

StitchReport stitch_region(std::vector<float>& bm, const std::vector<int>& base_set,
                           std::vector<float>& am, const std::vector<int>& region_set) {
  if (bm.size() != am.size()) throw Error("stitch_region: models of different sizes");
  if (region_set.empty()) throw Error("stitch_region: empty region");
  StitchReport rep;
  // Eq. 3 over the overlap (both sets are sorted).
  std::vector<int> overlap;
  std::set_intersection(region_set.begin(), region_set.end(), base_set.begin(), base_set.end(),
                        std::back_inserter(overlap));
  double s[3] = {0, 0, 0};
  for (int i : overlap)
    for (int d = 0; d < 3; ++d) s[d] += bm[3 * i + d] - am[3 * i + d];
  for (int d = 0; d < 3; ++d) rep.offset[d] = overlap.empty() ? 0.f : static_cast<float>(s[d] / overlap.size());
  // Eq. 4.
  for (int i : region_set)
    for (int d = 0; d < 3; ++d) am[3 * i + d] += rep.offset[d] / 2;
  // Eq. 5 and the region mean mu_A.
  float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
  double mu[2] = {0, 0};
  for (int i : region_set)
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min(lo[d], am[3 * i + d]);
      hi[d] = std::max(hi[d], am[3 * i + d]);
      mu[d] += am[3 * i + d];
    }
  for (int d = 0; d < 2; ++d) {
    mu[d] /= region_set.size();
    rep.extent[d] = std::max(hi[d] - lo[d], 1e-6f);
  }
  // Eq. 6-8.
  for (int j : region_set) {
    const double ex = (mu[0] - am[3 * j]) / rep.extent[0];
    const double ey = (mu[1] - am[3 * j + 1]) / rep.extent[1];
    const double delta = std::sqrt(ex * ex + ey * ey);
    const float a = static_cast<float>(std::clamp(1.0 - transition_weight(delta), 0.0, 1.0));
    for (int d = 0; d < 3; ++d) bm[3 * j + d] = bm[3 * j + d] * (1 - a) + am[3 * j + d] * a;
  }
  return rep;
}

}  // namespace headcast
