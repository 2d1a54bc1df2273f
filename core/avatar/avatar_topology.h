#pragma once
// What a live client needs once per session to draw every mesh version: the GLB's
// export mesh without its positions. Export vertices are GPU-style (one per UV, so UV
// seams split a model vertex); a mesh version sends each split model vertex once
// ("positions"), and position_index maps export vertices back to them. Normals are not
// sent: the topology never changes, so a client recomputes them from the positions.
#include <array>
#include <string>
#include <vector>

#include "core/avatar/expression_basis.h"

namespace headcast {

class FaceModel;

struct AvatarPrimitive {
  std::string material;
  std::vector<uint32_t> indices;  // triangles over export vertices
  bool textured = false;          // samples the avatar texture (the skin)
  std::array<float, 4> base_color{1, 1, 1, 1};
  bool double_sided = false;
};

struct AvatarTopology {
  std::vector<int> position_vertex;     // model vertex of each position
  std::vector<uint32_t> position_index; // per export vertex: its position
  std::vector<float> uvs;               // 2 per export vertex (glTF)
  std::vector<AvatarPrimitive> primitives;
  std::vector<std::string> morph_target_names;
  std::vector<uint32_t> landmark_positions;  // 68, iBUG order
  std::vector<float> base_positions_m;       // the model's neutral head, 3 per position
  ExpressionRig rig;  // the 53 expression shapes at the positions (expression_basis.h)

  int num_positions() const { return static_cast<int>(position_vertex.size()); }
  int num_export_vertices() const { return static_cast<int>(position_index.size()); }

  // The default export mesh's topology. Throws Error if a landmark is not exported.
  static AvatarTopology build(const FaceModel& model);

  // Positions (metres, 3 per position) of a model shape (V*3 floats, cm).
  std::vector<float> positions_m(const std::vector<float>& vertices_cm) const;
  // Per export vertex positions (3 floats each) from per-position ones.
  std::vector<float> expand(const std::vector<float>& positions) const;
};

}  // namespace headcast
