#include "core/shape/region_weights.h"

#include <algorithm>
#include <numeric>

#include "core/common/error.h"

namespace headcast {

RegionWeights region_weights(const std::vector<double>& errors, const WeightParams& p) {
  if (errors.empty()) throw Error("no database heads to weight");
  std::vector<int> order(errors.size());
  std::iota(order.begin(), order.end(), 0);
  const int k = std::min<int>(p.max_matches, static_cast<int>(errors.size()));
  std::partial_sort(order.begin(), order.begin() + k, order.end(),
                    [&](int a, int b) { return errors[a] < errors[b] || (errors[a] == errors[b] && a < b); });
  int keep = k;
  if (k >= 2 && errors[order[1]] > p.single_match_ratio * errors[order[0]]) keep = 1;
  RegionWeights w;
  w.heads.assign(order.begin(), order.begin() + keep);
  for (int i : w.heads) w.errors.push_back(std::max(errors[i], 0.0));
  if (w.errors[0] <= 0.0) {  // an exact match takes everything
    w.heads.resize(1);
    w.errors.resize(1);
    w.weights = {1.0};
    return w;
  }
  double sum = 0;
  for (double e : w.errors) sum += 1.0 / e;
  for (double e : w.errors) w.weights.push_back((1.0 / e) / sum);
  return w;
}

}  // namespace headcast
