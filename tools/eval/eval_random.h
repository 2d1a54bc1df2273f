#pragma once
// The evaluation's random numbers: std::mt19937_64 (whose output the C++ standard fixes)
// with our own uniform and Box-Muller normal variates, so that the same seed gives the
// same test heads, poses and lights with every compiler and standard library
// (std::uniform_real_distribution and std::normal_distribution are implementation-defined).
#include <cstdint>
#include <random>

namespace headcast::eval {

class EvalRandom {
 public:
  explicit EvalRandom(uint64_t seed) : rng_(seed) {}
  // Uniform in (0, 1] from the top 53 bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Integer in [0, n) (n > 0).
  int below(int n);
  // Standard normal (Box-Muller; the second variate of each pair is kept for the next call).
  double normal();
  // Standard normal truncated to [-limit, limit] by rejection (a true truncated normal,
  // not a clamp, so there is no pile-up at the limits).
  double truncated_normal(double limit);
  // A child seed, so that one stream can seed independent ones.
  uint64_t next_seed() { return rng_(); }

 private:
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace headcast::eval
