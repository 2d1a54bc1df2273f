#include "core/shape/landmark_morph.h"

#include <cmath>

namespace headcast {

std::array<float, 68> MorphParams::default_sigma() {
  std::array<float, 68> s{};
  auto set = [&](int first, int last, float v) {
    for (int i = first; i <= last; ++i) s[i - 1] = v;
  };
  set(1, 17, 2.0f);   // jaw line: the largest areas
  set(18, 27, 1.5f);  // brows
  set(28, 31, 1.2f);  // nose bridge and tip
  set(32, 36, 0.9f);  // nostrils
  set(37, 48, 0.8f);  // eyes
  set(49, 60, 1.0f);  // outer lips
  set(61, 68, 0.8f);  // inner lips
  return s;
}

double adjustment_weight(double d, double sigma, double k) {
  return 1.0 - 1.0 / (1.0 + std::exp(7.0 * (0.5 - d / (sigma * sigma * k))));
}

void morph_pass(std::vector<float>& x, const std::array<int, 68>& lm,
                const std::array<Eigen::Vector3f, 68>& F, const MorphParams& p, int pass) {
  struct Feature {
    Eigen::Vector3f target, move;
    float scale;   // sigma^2 * k
    float reach2;  // squared distance beyond which awf < min_weight
  };
  std::vector<Feature> features;
  // awf(d) < w  <=>  d > scale * (0.5 + ln(1/w - 1) / 7)
  const float reach_factor = 0.5f + std::log(1.f / p.min_weight - 1.f) / 7.f;
  for (int i = 0; i < 68; ++i) {
    if (p.sigma[i] > p.max_sigma[pass]) continue;
    const Eigen::Vector3f bm(&x[3 * lm[i]]);
    const float scale = p.sigma[i] * p.sigma[i] * p.k[pass];
    const float reach = scale * reach_factor;
    features.push_back({F[i], F[i] - bm, scale, reach * reach});  // Eq. 9
  }
  const int V = static_cast<int>(x.size() / 3);
  std::vector<float> out(x);
  for (int j = 0; j < V; ++j) {
    const Eigen::Vector3f v(&x[3 * j]);
    Eigen::Vector3f s = Eigen::Vector3f::Zero();
    float r = 0;
    for (const Feature& f : features) {
      const float d2 = (f.target - v).squaredNorm();  // Eq. 10: |F_i - BM_j|
      if (d2 > f.reach2) continue;
      const float w = static_cast<float>(adjustment_weight(std::sqrt(d2), 1.0, f.scale));  // Eq. 11
      s += w * f.move;  // Eq. 12
      r += w;           // Eq. 13
    }
    if (r > 1.f) s /= r;  // Eq. 14
    for (int d = 0; d < 3; ++d) out[3 * j + d] += s[d];
  }
  x.swap(out);
}

void morph_to_landmarks(std::vector<float>& x, const std::array<int, 68>& lm,
                        const std::array<Eigen::Vector3f, 68>& F, const MorphParams& p) {
  for (int pass = 0; pass < 3; ++pass) morph_pass(x, lm, F, p, pass);
}

}  // namespace headcast
