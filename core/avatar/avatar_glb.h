#pragma once
// An AvatarVersion as the GLB file that GetAvatar serves and --out-dir keeps.
#include <cstdint>
#include <vector>

#include "core/avatar/avatar_version.h"

namespace headcast {

class FaceModel;

// The export mesh of the version (with its 53 morph targets unless `options` leaves them
// out), its textures, if any, and the eyelash strands. What GetAvatar, --out-dir and
// `headcast reconstruct` write. Throws Error if the version has no mesh or a texture
// names no exported material.
ExportMesh avatar_export_mesh(const FaceModel& model, const AvatarVersion& version,
                              const ExportOptions& options = {});

std::vector<uint8_t> encode_avatar_glb(const FaceModel& model, const AvatarVersion& version);

}  // namespace headcast
