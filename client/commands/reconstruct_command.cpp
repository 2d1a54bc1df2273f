// `headcast reconstruct`: a frontal photo -> a rig-ready 3D head (GLB, optional OBJ) with
// the paper's shape method (regions matched against the head database, blended,
// stitched and morphed onto the detected landmarks).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "client/command_registry.h"
#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "core/database/head_render.h"
#include <opencv2/imgcodecs.hpp>
#include "core/database/database_cache.h"
#include "core/io/glb_writer.h"
#include "core/io/image_input.h"
#include "core/io/mesh_export.h"
#include "core/io/obj_writer.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"

namespace headcast::cli {
namespace {

struct ReconstructOptions {
  std::string frontal, output, obj, db, landmark_model, preview;
  double focal_px = 0;
  int min_face_px = 80;
  bool no_morph_targets = false;
};

FaceLandmarks pick_face(const std::vector<FaceLandmarks>& faces, const std::string& path, int min_face_px) {
  if (faces.empty()) throw Error("no face found in '" + path + "'");
  if (faces.size() > 1)
    std::fprintf(stderr, "headcast: warning: %zu faces in '%s'; using the largest\n", faces.size(), path.c_str());
  const FaceLandmarks& f = faces.front();
  if (f.box.width < min_face_px)
    throw Error("the face in '" + path + "' is too small (" + std::to_string(static_cast<int>(f.box.width)) +
                " px wide; at least " + std::to_string(min_face_px) + " px are needed)");
  return f;
}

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

void run_reconstruct(const ReconstructOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat image = read_image_or_throw(o.frontal);
  auto detector = make_dlib_landmark_detector(o.landmark_model);
  const FaceLandmarks face = pick_face(detector->detect(image), o.frontal, o.min_face_px);

  const FaceModel model = FaceModel::load_default();
  const HeadDatabase db = load_or_build_database(model, o.db.empty() ? default_database_path() : o.db, true);
  const ShapeReconstructor reconstructor(model, db);
  PinholeIntrinsics k = PoseIntrinsics::for_image(image.size());
  if (o.focal_px > 0) k.fx = k.fy = o.focal_px;
  const ShapeResult shape = reconstructor.reconstruct(image, face.points, k);

  ExportOptions eo;
  eo.include_morph_targets = !o.no_morph_targets;
  const ExportMesh mesh = build_export_mesh(model, shape.vertices, eo);
  write_glb(o.output, mesh);
  if (!o.obj.empty()) write_obj(o.obj, mesh);
  if (!o.preview.empty()) write_preview(o.preview, model, shape.vertices);

  std::printf("head pose: yaw %.1f, pitch %.1f, roll %.1f deg\n", shape.targets.rotation.yaw_deg,
              shape.targets.rotation.pitch_deg, shape.targets.rotation.roll_deg);
  for (int r = 0; r < kNumRegions; ++r) {
    std::printf("%-5s (%s):", region_name(static_cast<Region>(r)), metric_name(db.region(static_cast<Region>(r)).metric));
    const RegionWeights& w = shape.matches[r];
    for (size_t i = 0; i < w.heads.size(); ++i)
      std::printf(" %s %.2f", db.name(w.heads[i]).c_str(), w.weights[i]);
    std::printf("\n");
  }
  std::printf("shape: %.1f ms (regions %.1f, blend %.1f, morph %.1f); total %.2f s\n",
              1e3 * (shape.seconds_regions + shape.seconds_blend + shape.seconds_morph), 1e3 * shape.seconds_regions,
              1e3 * shape.seconds_blend, 1e3 * shape.seconds_morph,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::printf("wrote %s%s%s\n", o.output.c_str(), o.obj.empty() ? "" : " and ", o.obj.c_str());
}

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<ReconstructOptions>();
  auto* cmd = app.add_subcommand("reconstruct", "Reconstruct a 3D head from a frontal photo (paper method)");
  cmd->add_option("--frontal", o->frontal, "Frontal photo of the face")->required();
  cmd->add_option("-o,--output", o->output, "GLB file to write")->required();
  cmd->add_option("--obj", o->obj, "Also write OBJ + MTL here");
  cmd->add_option("--db", o->db, "Head database cache (default: $HEADCAST_DB or data/cache/heads-217.hcdb, built if missing)");
  cmd->add_option("--landmark-model", o->landmark_model, "dlib 68-point shape predictor file");
  cmd->add_option("--focal", o->focal_px, "Camera focal length in pixels (default: the image width)");
  cmd->add_option("--min-face", o->min_face_px, "Smallest usable face width in pixels")->capture_default_str();
  cmd->add_option("--preview", o->preview, "Also write a PNG with three renders of the result (yaw -30, 0, +30)");
  cmd->add_flag("--no-morph-targets", o->no_morph_targets, "Leave out the 53 ARKit expression morph targets");
  cmd->callback([o] { run_reconstruct(*o); });
});

}  // namespace
}  // namespace headcast::cli
