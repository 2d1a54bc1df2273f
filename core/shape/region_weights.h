#pragma once
// Paper Eq. 1: blend weights from the per-head errors of one region.
#include <vector>

namespace headcast {

struct WeightParams {
  int max_matches = 3;  // "the 3 smallest errors"
  // "Sometimes 1, when the 2nd and 3rd matches are much worse": keep only the best match
  // when E_2 > single_match_ratio * E_1 (the paper gives no threshold).
  double single_match_ratio = 1.5;
};

struct RegionWeights {
  std::vector<int> heads;        // the index set I, best first
  std::vector<double> weights;   // W_i for i in I, summing to 1
  std::vector<double> errors;    // E_i for i in I
};

// W_i = (1/E_i) / sum_{j in I} (1/E_j). An error of exactly zero (the query is that
// database image) gives that head the whole weight.
RegionWeights region_weights(const std::vector<double>& errors, const WeightParams& params = {});

}  // namespace headcast
