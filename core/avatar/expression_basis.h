#pragma once
// The rig as a live client receives it (Topology.expression_basis): the 53 expression
// shapes of the ICT model at the avatar topology's positions, sparse and int16-quantised.
//
// Why it is identity-independent, and so sent once per session: the ICT Face Model is
// linear, shape = neutral + sum identity_k * a_k + sum expression_j * w_j, and each
// expression delta is one fixed vector for every identity (core/model/face_model.h,
// add_expression). The daemon's own GLB stores exactly these deltas as its morph targets
// (core/io/mesh_export.cpp), so a new shape version never changes the rig.
//
// Sparse: a position is listed when its largest delta component is at least
// kRigZeroBelowM, the same threshold the GLB writer uses (ExportOptions::morph_zero_below_m,
// 10 µm, far below a texel on the face), so the wire rig drops exactly what the GLB drops.
// Quantised: q = round(delta / scale_m), scale_m = largest |component| of the target / 32767.
// The model itself is stored that way (data/ict/HEADCAST.md: one int16 scale per
// expression), so the step here equals the model's and the error is float rounding only.
#include <cstdint>
#include <string>
#include <vector>

namespace headcast {

class FaceModel;
struct AvatarTopology;

constexpr float kRigZeroBelowM = 1e-5f;

struct SparseMorphTarget {
  std::string name;                 // ARKit-style, FaceModel::expression_names()
  std::vector<uint32_t> positions;  // ascending indices into the topology's positions
  std::vector<int16_t> q;           // 3 per listed position (x, y, z)
  float scale_m = 0;                // metres per q unit

  // Dense deltas, 3 floats (metres) per position of a topology with num_positions.
  // Throws Error if a listed position is out of range or the sizes disagree.
  std::vector<float> dense(int num_positions) const;
};

struct ExpressionRig {
  std::vector<SparseMorphTarget> targets;  // in FaceModel::expression_names() order
  bool empty() const { return targets.empty(); }
  // Bytes of payload (4 per listed position index, 6 per delta triple, 4 per scale):
  // an upper bound of what the rig adds to a serialized Topology.
  size_t payload_bytes() const;
};

// The rig of the model's expressions at the topology's positions.
ExpressionRig build_expression_rig(const FaceModel& model, const AvatarTopology& topology,
                                   float zero_below_m = kRigZeroBelowM);

}  // namespace headcast
