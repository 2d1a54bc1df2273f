#pragma once
// Deterministic random heads from the ICT identity modes: the default database is 217
// of them (the paper's database size). The normal variates come from our own
// Box-Muller transform over std::mt19937_64, whose output the C++ standard fixes, so the
// same seed gives the same heads with every compiler and standard library
// (std::normal_distribution is implementation-defined).
#include <cstdint>
#include <vector>

namespace headcast {

struct HeadSamplerParams {
  int count = 217;
  uint64_t seed = 20190217;
  int modes = 100;
  double truncate_sd = 2.5;  // |c_k| is clamped here: avoids implausible extremes
};

// count x modes identity coefficients (standard deviations).
std::vector<std::vector<float>> sample_identity_coefficients(const HeadSamplerParams& params);

}  // namespace headcast
