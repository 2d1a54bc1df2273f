#include "core/avatar/avatar_glb.h"

#include "core/common/error.h"
#include "core/io/glb_writer.h"

namespace headcast {

ExportMesh avatar_export_mesh(const FaceModel& model, const AvatarVersion& version, const ExportOptions& options) {
  if (!version.vertices_cm) throw Error("avatar: the version has no mesh yet");
  ExportMesh mesh = build_export_mesh(model, *version.vertices_cm, options);
  if (version.textures)
    for (const MaterialTexture& t : *version.textures) attach_texture(mesh, t.material, t.texture);
  // The finished avatar's eyelashes are strands (alphaMode MASK); the live topology
  // (avatar_topology.h) has no texture for them and streams the plain cards.
  attach_eyelash_strands(mesh, model);
  return mesh;
}

std::vector<uint8_t> encode_avatar_glb(const FaceModel& model, const AvatarVersion& version) {
  return encode_glb(avatar_export_mesh(model, version));
}

}  // namespace headcast
