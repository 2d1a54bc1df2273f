#pragma once
// The daemon's texture maker (an AvatarTextureFn): core/texture's TextureBuilder over the
// slots' frames, each frame seen through the camera that maps the reconstructed shape
// onto its landmarks (as `headcast reconstruct` does), encoded as JPEG for the three
// textured materials of the export mesh (skin = face tile, head, eyes).
#include <memory>
#include <optional>

#include "core/avatar/incremental_avatar.h"
#include "core/texture/texture_builder.h"

namespace headcast::service {

class AvatarTexturer {
 public:
  // Precomputes the builder (~0.3 s at 2048). Keeps a reference to the model.
  AvatarTexturer(const FaceModel& model, const TextureParams& params, int jpeg_quality = 90);

  // nullopt when there is no frontal frame. Throws Error from the texture pipeline.
  std::optional<AvatarTextures> operator()(const std::vector<float>& vertices_cm, const AvatarSlots& slots) const;

 private:
  const FaceModel& model_;
  TextureBuilder builder_;
  int jpeg_quality_;
};

}  // namespace headcast::service
