#pragma once
// Paper section 2.5, Eq. 9-14: morph the blended model so that its 68 landmark vertices
// meet the detected feature points, in three passes from general to detailed.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace headcast {

struct MorphParams {
  // sigma_i per iBUG landmark (cm^0.5 in effect: the fall-off distance is sigma^2 * k,
  // see awf). Large for features that define large areas (jaw, brows), small for fine
  // ones (eyes, nostrils, inner lips).
  std::array<float, 68> sigma = default_sigma();
  // The three passes: k of each pass, and the largest sigma that still takes part
  // (features with a larger sigma get weight zero in that pass).
  std::array<float, 3> k = {2.0f, 1.0f, 0.5f};
  std::array<float, 3> max_sigma = {10.f, 1.2f, 0.9f};
  // awf below this is treated as zero (saves the exp() for far vertices).
  float min_weight = 1e-4f;

  static std::array<float, 68> default_sigma();
};

// Eq. 11: awf(d) = 1 - 1 / (1 + exp(7 * (0.5 - d / (sigma^2 k)))).
double adjustment_weight(double d, double sigma, double k);

// One pass of Eq. 9-14 over every vertex, using the landmarks whose sigma <= max_sigma.
void morph_pass(std::vector<float>& vertices, const std::array<int, 68>& landmark_vertices,
                const std::array<Eigen::Vector3f, 68>& targets, const MorphParams& params, int pass);

// The three passes.
void morph_to_landmarks(std::vector<float>& vertices, const std::array<int, 68>& landmark_vertices,
                        const std::array<Eigen::Vector3f, 68>& targets, const MorphParams& params = {});

}  // namespace headcast
