#include "core/shape/shape_reconstructor.h"

#include <chrono>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/shape/region_blend.h"

namespace headcast {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

ShapeReconstructor::ShapeReconstructor(const FaceModel& model, const HeadDatabase& db, ShapeParams params)
    : model_(model), db_(db), params_(std::move(params)), regions_(compute_mesh_regions(model)) {
  if (db.num_vertices() != model.num_vertices())
    throw Error("the head database does not match the face model's topology");
}

ShapeResult ShapeReconstructor::reconstruct(const cv::Mat& image, const Landmarks2d& landmarks,
                                            const PoseIntrinsics& intrinsics) const {
  ShapeResult res;
  auto t0 = std::chrono::steady_clock::now();
  // Section 2.3: errors and weights per region.
  const RegionImages query = db_.region_images(image, landmarks);
  for (int r = 0; r < kNumRegions; ++r)
    res.matches[r] = region_weights(db_.region_errors(static_cast<Region>(r), query.images[r]), params_.weights);
  res.seconds_regions = seconds_since(t0);

  // Section 2.4: the base model, then nose, eyes and mouth stitched onto it.
  t0 = std::chrono::steady_clock::now();
  const int V = db_.num_vertices();
  res.vertices = blend_heads(db_.all_vertices(), V, res.matches[static_cast<int>(Region::kRest)]);
  const std::vector<int>& base_set = regions_.of(Region::kRest);
  for (Region r : {Region::kNose, Region::kEyes, Region::kMouth}) {
    std::vector<float> added = blend_heads(db_.all_vertices(), V, res.matches[static_cast<int>(r)]);
    stitch_region(res.vertices, base_set, added, regions_.of(r));
  }
  res.seconds_blend = seconds_since(t0);

  // Section 2.5: landmark targets from the image, then the three morph passes.
  t0 = std::chrono::steady_clock::now();
  res.targets = landmark_targets(res.vertices, model_.landmark_vertices(), landmarks, intrinsics,
                                 image.cols, image.rows);
  if (params_.apply_morph) morph_to_landmarks(res.vertices, model_.landmark_vertices(), res.targets.points, params_.morph);
  res.seconds_morph = seconds_since(t0);
  return res;
}

}  // namespace headcast
