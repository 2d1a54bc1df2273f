#pragma once
// One complete avatar of a session: the shape and (once side views gave one) the texture.
// Versions are immutable once made and shared by pointer between the reconstruction
// worker, the publisher and every subscriber, so handing one on never copies a mesh.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/io/mesh_export.h"
#include "core/tracking/slot.h"  // the views an avatar is made of: one per Slot

namespace headcast {

// A texture and the export material (ExportPrimitive::material, e.g. "skin") it maps.
struct MaterialTexture {
  std::string material;
  ExportTexture texture;
};
using AvatarTextures = std::vector<MaterialTexture>;

struct AvatarVersion {
  uint64_t mesh_version = 0;     // 1 = the first mesh; +1 per new shape
  uint64_t texture_version = 0;  // 0 = untextured; +1 per new texture
  std::shared_ptr<const std::vector<float>> vertices_cm;  // V*3, model frame
  std::shared_ptr<const AvatarTextures> textures;          // null while untextured
  // The slot revisions (AvatarSlots::revision) the shape was made from, and the ones and
  // the mesh version the textures were made from (they lag one version behind a new shape).
  std::array<uint64_t, kNumSlots> slot_revisions{}, texture_slot_revisions{};
  uint64_t texture_mesh_version = 0;
  double seconds_shape = 0, seconds_texture = 0;  // what making it cost
};

}  // namespace headcast
