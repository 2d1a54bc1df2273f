#pragma once
// Paper section 2.4, Eq. 2-8: blend a model per region from the database heads and
// stitch the regions onto the base ("rest of face") model.
#include <vector>

#include "core/shape/region_weights.h"

namespace headcast {

// Eq. 2: sum_i W_i * M_i over the whole vertex array (heads: N x V*3 floats).
std::vector<float> blend_heads(const float* heads, int vertices_per_head, const RegionWeights& w);

// Eq. 7: twf(delta) = 1.013 - 1.019 / (1 + (delta / 0.264)^3.244).
double transition_weight(double delta);

struct StitchReport {
  float offset[3] = {0, 0, 0};  // s_BA of Eq. 3 (cm)
  float extent[2] = {0, 0};     // Delta of Eq. 5 (cm)
};

// Eq. 3-8 for one added region A with vertex set region_a, onto base_model in place.
//  s_BA = mean over I_AB = I_A ∩ I_B of (v^B - v^A)               (Eq. 3)
//  v^A += s_BA / 2 on I_A                                           (Eq. 4)
//  Delta = per-axis (x, y) extent of the moved region               (Eq. 5)
//  delta_j = || (mu_A - v_j^A) / Delta ||, per component             (Eq. 6)
//  BM_j = BM_j * (1 - a_j) + AM_j * a_j, a_j = clamp(1 - twf(delta_j), 0, 1)   (Eq. 8)
// The last line is METHOD.md's reading of Eq. 8: the added model dominates at its
// centre and fades into the base at its border. region_model is modified (Eq. 4).
StitchReport stitch_region(std::vector<float>& base_model, const std::vector<int>& base_set,
                           std::vector<float>& region_model, const std::vector<int>& region_set);

}  // namespace headcast
