// `headcast reconstruct`: a frontal photo (and optional side views, or a video) -> a
// textured, rig-ready 3D head (GLB, optional OBJ): the paper's shape method (regions
// matched against the head database, blended, stitched and morphed onto the landmarks)
// and texture from the views.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <optional>
#include <opencv2/imgcodecs.hpp>

#include "client/command_registry.h"
#include "client/commands/reconstruct_views.h"
#include "core/avatar/avatar_builder.h"
#include "core/avatar/avatar_glb.h"
#include "core/common/binary_io.h"
#include "core/io/glb_writer.h"
#include "core/common/error.h"
#include "core/database/database_cache.h"
#include "core/render/head_render.h"
#include "core/io/mesh_export.h"
#include "core/io/obj_writer.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/fitting/landmark_fit.h"
#include "core/shape/shape_methods.h"
#include "core/shape/shape_reconstructor.h"

namespace headcast::cli {
namespace {

struct ReconstructOptions {
  ViewOptions views;
  std::string output, obj, db, preview;
  bool no_morph_targets = false, png_texture = false, no_texture = false, build_db = false;
  int texture_size = 2048;
  std::string texture_method = "projective";
  std::string method = shape_method_name(kDefaultShapeMethod);
};

// Three grey renders of the result (yaw -30, 0, +30) side by side, to check it at a glance.
void write_preview(const std::string& path, const FaceModel& model, const std::vector<float>& vertices) {
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  std::vector<cv::Mat> views;
  for (double yaw : {-30.0, 0.0, 30.0}) {
    HeadRenderSetup setup;
    setup.width = 360;
    setup.height = 400;
    setup.horizontal_fov_deg = 30;
    setup.rotation.yaw_deg = yaw;
    views.push_back(render_head(model, vertices, setup, mask).image);
  }
  cv::Mat strip;
  cv::hconcat(views, strip);
  std::vector<uchar> png;
  if (!cv::imencode(".png", strip, png)) throw Error("cannot encode the preview image");
  write_file_atomic(path, png.data(), png.size());
}

void print_summary(const InputViews& views, const MethodShape& shape, ShapeMethod method, const HeadDatabase* db) {
  std::printf("views: frontal %s (yaw %.1f)", views.frontal.name.c_str(), views.frontal.pose.yaw_deg);
  if (views.left) std::printf(", left %s (yaw %.1f)", views.left->name.c_str(), views.left->pose.yaw_deg);
  if (views.right) std::printf(", right %s (yaw %.1f)", views.right->name.c_str(), views.right->pose.yaw_deg);
  std::printf("\nshape method: %s", shape_method_name(method));
  if (shape.fit) std::printf(" (landmark fit over %zu views, rms %.2f px)", shape.fit->poses.size(), shape.fit->rms_px);
  std::printf("\n");
  // The frontal view's pose against the reconstructed head (the regions' camera), else the
  // tracker's estimate against the neutral head.
  const HeadRotation pose = shape.regions ? shape.regions->targets.rotation : views.frontal.pose.rotation();
  std::printf("head pose: yaw %.1f, pitch %.1f, roll %.1f deg\n", pose.yaw_deg, pose.pitch_deg, pose.roll_deg);
  if (!shape.regions || !db) return;
  const ShapeResult& regions = *shape.regions;
  for (int r = 0; r < kNumRegions; ++r) {
    const Region region = static_cast<Region>(r);
    std::printf("%-5s (%s):", region_name(region), metric_name(db->region(region).metric));
    const RegionWeights& w = regions.matches[r];
    for (size_t i = 0; i < w.heads.size(); ++i) std::printf(" %s %.2f", db->name(w.heads[i]).c_str(), w.weights[i]);
    std::printf("\n");
  }
}

void run_reconstruct(const ReconstructOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const ShapeMethod method = parse_shape_method(o.method);
  // The daemon's --db rule, checked before the photos are read so the answer comes at once.
  if (shape_method_needs_database(method)) check_database_path(o.db, o.build_db);
  InputViews views = load_views(o.views);

  const FaceModel model = FaceModel::load_default();
  // Only the methods that match against the database load it (and build it on first use).
  std::optional<HeadDatabase> db;
  std::optional<ShapeReconstructor> reconstructor;
  if (shape_method_needs_database(method)) {
    db = load_or_build_database(model, o.db.empty() ? default_database_path() : o.db, true);
    reconstructor.emplace(model, *db);
  }
  const LandmarkFitter fitter = make_landmark_fitter(model);
  drop_other_people(views, fitter, model);
  const ShapeMethods methods = reconstructor ? ShapeMethods(*reconstructor, fitter) : ShapeMethods(fitter);
  // The daemon's avatar builder: the same views give the same head and textures.
  AvatarBuilderParams bp;
  bp.method = method;
  bp.png_textures = o.png_texture;
  if (o.no_texture) {
    bp.texture.reset();
  } else {
    bp.texture->size = o.texture_size;
    bp.texture->method = o.texture_method == "paper" ? TextureMethod::kPaper : TextureMethod::kProjective;
  }
  const AvatarBuilder builder(model, methods, bp);
  const std::vector<FaceView> input = face_views(views);
  const MethodShape shape = builder.shape(input);

  AvatarVersion avatar;
  avatar.mesh_version = 1;
  avatar.vertices_cm = std::make_shared<const std::vector<float>>(shape.vertices);
  double texture_ms = 0;
  if (builder.textured()) {
    const auto t = std::chrono::steady_clock::now();
    if (auto tex = builder.textures(shape.vertices, input)) {
      avatar.textures = std::make_shared<const AvatarTextures>(std::move(*tex));
      avatar.texture_version = 1;
    }
    texture_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  }
  ExportOptions eo;
  eo.include_morph_targets = !o.no_morph_targets;
  const ExportMesh mesh = avatar_export_mesh(model, avatar, eo);
  // Every file is written to a temporary name and renamed: never a half-finished file.
  write_glb(o.output, mesh);
  if (!o.obj.empty()) write_obj(o.obj, mesh);
  if (!o.preview.empty()) write_preview(o.preview, model, shape.vertices);

  print_summary(views, shape, method, db ? &*db : nullptr);
  std::printf("shape: %.1f ms (%s); texture %.1f ms (%s); total %.2f s\n", 1e3 * shape.seconds,
              shape_method_name(method), texture_ms,
              o.no_texture ? "none" : o.texture_method.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::printf("wrote %s%s%s\n", o.output.c_str(), o.obj.empty() ? "" : " and ", o.obj.c_str());
}

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<ReconstructOptions>();
  auto* cmd = app.add_subcommand("reconstruct",
                                 "Reconstruct a textured, rig-ready 3D head from a frontal photo (and optional "
                                 "side views) or a video");
  cmd->add_option("--frontal", o->views.frontal, "Frontal photo of the face");
  cmd->add_option("--left", o->views.left,
                  "Side view that shows the subject's LEFT cheek (their head turned to their right, yaw ~ -30)");
  cmd->add_option("--right", o->views.right,
                  "Side view that shows the subject's RIGHT cheek (their head turned to their left, yaw ~ +30). "
                  "Swapped side views are recognised by their estimated yaw and used the right way round, with "
                  "a warning");
  cmd->add_option("--video", o->views.video,
                  "Video of the head turning: the tracker picks the best frontal and +-30 degree frames");
  cmd->add_option("-o,--output", o->output, "GLB file to write")->required();
  cmd->add_option("--obj", o->obj, "Also write OBJ + MTL + texture here");
  cmd->add_option("--db", o->db,
                  "Head database cache for the methods that use it (mean, regions, regions-fit; default: "
                  "$HEADCAST_DB or data/cache/heads-217.hcdb, built if missing); a --db that does "
                  "not exist is an error unless --build-db");
  cmd->add_flag("--build-db", o->build_db, "Build the --db file if it does not exist (~5 s, 79 MB)");
  cmd->add_option("--landmark-model", o->views.landmark_model, "dlib 68-point shape predictor file");
  cmd->add_option("--landmarker", o->views.landmarker, landmarker_help())
      ->check(CLI::IsMember(landmarker_names()))
      ->capture_default_str();
  cmd->add_option("--focal", o->views.focal_px, "Camera focal length in pixels (default: the image width)");
  cmd->add_option("--min-face", o->views.min_face_px, "Smallest usable face width in pixels")->capture_default_str();
  cmd->add_option("--texture-size", o->texture_size, "Face texture size in texels")
      ->check(CLI::Range(256, 8192))
      ->capture_default_str();
  cmd->add_option("--texture-method", o->texture_method,
                  "paper: piecewise-affine warps of the views (paper 2.6); projective: the mesh projected into "
                  "every view with visibility (default, measured better: docs/TEXTURE.md)")
      ->check(CLI::IsMember({"paper", "projective"}))
      ->capture_default_str();
  cmd->add_option("--method", o->method,
                  "Shape method: mean (the average head), regions (the paper's), fit (landmark fit of the "
                  "identity modes over all views), regions-fit (the paper's head refined by that fit), "
                  "robust-fit (the fit with dlib's measured per-part landmark noise; default, measured best: "
                  "docs/EVALUATION.md), dense-fit (robust-fit over the mesh landmarker's 468 points where "
                  "there are any) or photo-fit (robust-fit refined by the views' photo-consistency)")
      ->check(CLI::IsMember(shape_method_names()))
      ->capture_default_str();
  cmd->add_flag("--png-texture", o->png_texture, "Embed PNG textures instead of JPEG");
  cmd->add_flag("--no-texture", o->no_texture, "Shape only");
  cmd->add_option("--preview", o->preview, "Also write a PNG with three renders of the result (yaw -30, 0, +30)");
  cmd->add_flag("--no-morph-targets", o->no_morph_targets, "Leave out the 53 ARKit expression morph targets");
  cmd->footer(
      "Views: either photos, --frontal IMAGE [--left L] [--right R], or --video V (not both). "
      "Bundled samples: data/samples/frontal.jpg, left.jpg, right.jpg, head_turn.avi.");
  cmd->callback([o] { run_reconstruct(*o); });
});

}  // namespace
}  // namespace headcast::cli
