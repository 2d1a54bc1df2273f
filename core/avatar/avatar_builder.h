#pragma once
// Views in, an avatar out: what `headcast reconstruct` and the daemon's reconstruction
// worker both run, so that the same views give the same head either way.
//
//   AvatarBuilder builder(model, shape_methods, params);   // once (~0.3 s: the texture layout)
//   MethodShape shape = builder.shape(views);               // the shape method over the views
//   AvatarTextures tex = builder.textures(shape.vertices, views);
//   ExportMesh mesh = avatar_export_mesh(model, version);   // avatar_glb.h: GLB / OBJ
//
// shape():    ShapeMethods over the views (frontal first): their 68 points through their
//             intrinsics, and the frontal image for the paper's regions.
// textures(): core/texture over the same views, each seen through the camera that maps
//             the new shape onto its landmarks (PnP, texture_view()), encoded for the
//             export mesh's three textured materials (core/io/material_names.h: skin =
//             the face tile, head, eyes).
// The daemon makes them as successive versions (IncrementalAvatar: a shape at once, its
// texture next); the CLI makes one of each.
#include <optional>
#include <vector>

#include "core/avatar/avatar_version.h"
#include "core/avatar/incremental_avatar.h"
#include "core/landmarks/face_view.h"
#include "core/photometric/view_cameras.h"  // texture_view
#include "core/shape/shape_methods.h"
#include "core/texture/texture_builder.h"
#include "core/texture/view_alignment.h"

namespace headcast {

class FaceModel;

struct AvatarBuilderParams {
  ShapeMethod method = kDefaultShapeMethod;
  std::optional<TextureParams> texture = TextureParams{};  // nullopt: untextured avatars
  bool png_textures = false;                               // else JPEG at jpeg_quality
  int jpeg_quality = 90;
  // The side views' cameras refined on the frontal view's detail before texturing
  // (view_alignment.h); nullopt: the landmarks' cameras as they are.
  std::optional<ViewAlignmentParams> align_views = ViewAlignmentParams{};
};

class AvatarBuilder {
 public:
  // Keeps references to the model and the shape methods. Throws Error on bad texture
  // parameters.
  AvatarBuilder(const FaceModel& model, const ShapeMethods& shape, AvatarBuilderParams params = {});

  ShapeMethod method() const { return params_.method; }
  const ShapeMethods& shape_methods() const { return shape_; }
  bool textured() const { return bool(texture_); }

  // Throws Error on bad input (no views; no frontal image for the regions).
  MethodShape shape(const std::vector<FaceView>& views) const;
  // The encoded textures of the shape `vertices_cm` (V*3, cm) from the views (the first is
  // the frontal one). nullopt when the builder is untextured or there is no view. Throws
  // Error from the texture pipeline.
  std::optional<AvatarTextures> textures(const std::vector<float>& vertices_cm,
                                         const std::vector<FaceView>& views) const;
  // textures() over the slots' frames (frontal first), for IncrementalAvatar.
  AvatarTextureFn slot_textures() const;

 private:
  const FaceModel& model_;
  const ShapeMethods& shape_;
  AvatarBuilderParams params_;
  std::optional<TextureBuilder> texture_;
};

}  // namespace headcast
