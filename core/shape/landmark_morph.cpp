#include "core/shape/landmark_morph.h"

#include <Eigen/Geometry>
#include <algorithm>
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
  // awf(d) < w  <=>  d > scale * (0.5 + ln(1/w - 1) / 7)
  const float reach_factor = 0.5f + std::log(1.f / p.min_weight - 1.f) / 7.f;
  const int V = static_cast<int>(x.size() / 3);
  // Accumulators of Eq. 12 and 13 per vertex. The movement f_i of every feature is taken
  // from the positions before this pass (Eq. 9), and a vertex's own weights depend only on
  // its own position, so updating in place afterwards is exact.
  // Structure of arrays, so the inner loop below vectorises (this file is compiled with
  // -ffast-math: see core/CMakeLists.txt), and blocks of consecutive vertices with their
  // bounding boxes, so a feature skips the blocks beyond its reach (mesh vertex order is
  // spatially coherent, so the boxes are small).
  constexpr int kBlock = 32;
  std::vector<float> px(V), py(V), pz(V), sx(V, 0.f), sy(V, 0.f), sz(V, 0.f), r(V, 0.f);
  for (int j = 0; j < V; ++j) px[j] = x[3 * j], py[j] = x[3 * j + 1], pz[j] = x[3 * j + 2];
  const int num_blocks = (V + kBlock - 1) / kBlock;
  std::vector<Eigen::AlignedBox3f> boxes(num_blocks);
  for (int b = 0; b < num_blocks; ++b)
    for (int j = b * kBlock; j < std::min(V, (b + 1) * kBlock); ++j) boxes[b].extend(Eigen::Vector3f(px[j], py[j], pz[j]));
  for (int i = 0; i < 68; ++i) {
    if (p.sigma[i] > p.max_sigma[pass]) continue;
    const Eigen::Vector3f move = F[i] - Eigen::Vector3f(&x[3 * lm[i]]);  // Eq. 9
    const float scale = p.sigma[i] * p.sigma[i] * p.k[pass];
    const float reach2 = (scale * reach_factor) * (scale * reach_factor);
    const float fx = F[i].x(), fy = F[i].y(), fz = F[i].z();
    const float mx = move.x(), my = move.y(), mz = move.z();
    const float slope = 7.f / scale;
    for (int b = 0; b < num_blocks; ++b) {
      if (boxes[b].squaredExteriorDistance(F[i]) > reach2) continue;
      const int end = std::min(V, (b + 1) * kBlock);
      for (int j = b * kBlock; j < end; ++j) {
        const float dx = fx - px[j], dy = fy - py[j], dz = fz - pz[j];
        const float d2 = dx * dx + dy * dy + dz * dz;  // Eq. 10: |F_i - BM_j|
        // Eq. 11: 1 - 1/(1 + e^(7 (0.5 - d / (sigma^2 k)))) = 1 / (1 + e^(7 d/(sigma^2 k) - 3.5)),
        // zero beyond the reach where it is below min_weight.
        const float w = d2 > reach2 ? 0.f : 1.f / (1.f + std::exp(slope * std::sqrt(d2) - 3.5f));
        sx[j] += w * mx;  // Eq. 12
        sy[j] += w * my;
        sz[j] += w * mz;
        r[j] += w;  // Eq. 13
      }
    }
  }
  for (int j = 0; j < V; ++j) {
    const float div = r[j] > 1.f ? r[j] : 1.f;  // Eq. 14
    x[3 * j] += sx[j] / div;
    x[3 * j + 1] += sy[j] / div;
    x[3 * j + 2] += sz[j] / div;
  }
}

void morph_to_landmarks(std::vector<float>& x, const std::array<int, 68>& lm,
                        const std::array<Eigen::Vector3f, 68>& F, const MorphParams& p) {
  for (int pass = 0; pass < 3; ++pass) morph_pass(x, lm, F, p, pass);
}

}  // namespace headcast
