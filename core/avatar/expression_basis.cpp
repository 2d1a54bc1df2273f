#include "core/avatar/expression_basis.h"

#include <algorithm>
#include <cmath>

#include "core/avatar/avatar_topology.h"
#include "core/common/error.h"
#include "core/model/face_model.h"

namespace headcast {

std::vector<float> SparseMorphTarget::dense(int num_positions) const {
  if (q.size() != 3 * positions.size())
    throw Error("rig: morph target '" + name + "' has " + std::to_string(q.size()) + " deltas for " +
                std::to_string(positions.size()) + " positions (3 each expected)");
  if (!(std::isfinite(scale_m) && scale_m >= 0))
    throw Error("rig: morph target '" + name + "' has no valid scale");
  std::vector<float> out(3 * static_cast<size_t>(std::max(num_positions, 0)), 0.f);
  for (size_t i = 0; i < positions.size(); ++i) {
    const uint32_t p = positions[i];
    if (p >= static_cast<uint32_t>(num_positions))
      throw Error("rig: morph target '" + name + "' moves position " + std::to_string(p) + ", past the " +
                  std::to_string(num_positions) + " positions");
    for (int a = 0; a < 3; ++a) out[3 * size_t{p} + a] = scale_m * q[3 * i + a];
  }
  return out;
}

size_t ExpressionRig::payload_bytes() const {
  size_t n = 0;
  for (const SparseMorphTarget& t : targets) n += 4 * t.positions.size() + 2 * t.q.size() + 4;
  return n;
}

ExpressionRig build_expression_rig(const FaceModel& model, const AvatarTopology& topology,
                                   float zero_below_m) {
  constexpr float kCmToM = 0.01f;
  ExpressionRig rig;
  rig.targets.resize(model.num_expressions());
  for (int j = 0; j < model.num_expressions(); ++j) {
    const std::vector<float> d = model.expression_shape(j);
    SparseMorphTarget& t = rig.targets[j];
    t.name = model.expression_names()[j];
    float largest = 0;
    std::vector<float> kept;
    for (int p = 0; p < topology.num_positions(); ++p) {
      const float* s = &d[3 * static_cast<size_t>(topology.position_vertex[p])];
      const float m = std::max({std::fabs(s[0]), std::fabs(s[1]), std::fabs(s[2])}) * kCmToM;
      // The GLB writer's test, on the same float values: the two drop the same positions.
      if (m < zero_below_m) continue;
      t.positions.push_back(static_cast<uint32_t>(p));
      for (int a = 0; a < 3; ++a) kept.push_back(s[a] * kCmToM);
      largest = std::max(largest, m);
    }
    t.scale_m = largest > 0 ? largest / 32767.f : 0.f;
    t.q.reserve(kept.size());
    for (float v : kept)
      t.q.push_back(static_cast<int16_t>(std::clamp(std::lround(v / t.scale_m), -32767L, 32767L)));
  }
  return rig;
}

}  // namespace headcast
