#include "service/avatar_texturer.h"

#include "core/io/material_names.h"
#include "core/model/face_model.h"
#include "core/shape/landmark_targets.h"
#include "core/texture/texture_encoding.h"

namespace headcast::service {

AvatarTexturer::AvatarTexturer(const FaceModel& model, const TextureParams& params, int jpeg_quality)
    : model_(model), builder_(model, params), jpeg_quality_(jpeg_quality) {}

std::optional<AvatarTextures> AvatarTexturer::operator()(const std::vector<float>& vertices_cm,
                                                         const AvatarSlots& slots) const {
  if (!slots.frontal()) return std::nullopt;
  std::vector<TextureView> views;
  // Frontal first: the builder measures the person's skin colour in the view with the
  // smallest |yaw|, and the slot order keeps that one first either way.
  for (const auto& best : slots.best) {
    if (!best) continue;
    const cv::Mat& img = best->image;
    const LandmarkTargets t = landmark_targets(vertices_cm, model_.landmark_vertices(), best->landmarks.points,
                                               PoseIntrinsics::for_image(img.size()), img.cols, img.rows);
    views.push_back(TextureView{img, best->landmarks.points, t.camera, t.rotation.yaw_deg});
  }
  const TextureResult tex = builder_.build(vertices_cm, views);
  const std::string mime = texture_mime(false);
  return AvatarTextures{{kSkinMaterial, {mime, encode_texture(tex.face_bgr, false, jpeg_quality_)}},
                        {kHeadMaterial, {mime, encode_texture(tex.head_bgr, false, jpeg_quality_)}},
                        {kEyesMaterial, {mime, encode_texture(tex.eyes_bgr, false, jpeg_quality_)}}};
}

}  // namespace headcast::service
