#include "core/database/head_sampler.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace headcast {

std::vector<std::vector<float>> sample_identity_coefficients(const HeadSamplerParams& p) {
  std::mt19937_64 rng(p.seed);
  // Uniform in (0, 1] from the top 53 bits.
  auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 1.0) / 9007199254740992.0; };
  std::vector<std::vector<float>> out(p.count, std::vector<float>(p.modes));
  for (auto& head : out) {
    for (int k = 0; k < p.modes; k += 2) {
      const double r = std::sqrt(-2.0 * std::log(uniform()));
      const double theta = 2.0 * M_PI * uniform();
      const double z[2] = {r * std::cos(theta), r * std::sin(theta)};
      for (int j = 0; j < 2 && k + j < p.modes; ++j)
        head[k + j] = static_cast<float>(std::clamp(z[j], -p.truncate_sd, p.truncate_sd));
    }
  }
  return out;
}

}  // namespace headcast
