#include "core/avatar/avatar_builder.h"

#include <cmath>

#include "core/common/error.h"
#include "core/io/material_names.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/shape/landmark_targets.h"
#include "core/texture/texture_encoding.h"

namespace headcast {

AvatarBuilder::AvatarBuilder(const FaceModel& model, const ShapeMethods& shape,
                             AvatarBuilderParams params)
    : model_(model), shape_(shape), params_(std::move(params)) {
  if (params_.texture) texture_.emplace(model_, *params_.texture);
}

MethodShape AvatarBuilder::shape(const std::vector<FaceView>& views) const {
  return shape_.reconstruct(params_.method, views);
}

std::optional<AvatarTextures> AvatarBuilder::textures(const std::vector<float>& vertices_cm,
                                                      const std::vector<FaceView>& views) const {
  if (!texture_ || views.empty()) return std::nullopt;
  std::vector<TextureView> seen;
  // Frontal first: the builder measures the person's skin colour in the view with the
  // smallest |yaw|, and the order keeps that one first either way.
  for (const FaceView& v : views) seen.push_back(texture_view(v, vertices_cm, model_));
  // The most frontal view is the reference the others are aligned to.
  if (params_.align_views) {
    size_t frontal = 0;
    for (size_t k = 1; k < seen.size(); ++k)
      if (std::abs(seen[k].yaw_deg) < std::abs(seen[frontal].yaw_deg)) frontal = k;
    align_view_cameras(model_, vertices_cm, seen, frontal, *params_.align_views);
  }
  const TextureResult tex = texture_->build(vertices_cm, seen);
  const bool png = params_.png_textures;
  const std::string mime = texture_mime(png);
  return AvatarTextures{
      {kSkinMaterial, {mime, encode_texture(tex.face_bgr, png, params_.jpeg_quality)}},
      {kHeadMaterial, {mime, encode_texture(tex.head_bgr, png, params_.jpeg_quality)}},
      {kEyesMaterial, {mime, encode_texture(tex.eyes_bgr, png, params_.jpeg_quality)}}};
}

AvatarTextureFn AvatarBuilder::slot_textures() const {
  return [this](const std::vector<float>& vertices_cm,
                const AvatarSlots& slots) -> std::optional<AvatarTextures> {
    if (!slots.frontal()) return std::nullopt;
    return textures(vertices_cm, slots.views());
  };
}

}  // namespace headcast
