#pragma once
// The paper's shape pipeline (sections 2.3-2.5) end to end: region errors against the
// database, weights (Eq. 1), region blends (Eq. 2), stitching (Eq. 3-8) in the order
// rest -> nose -> eyes, mouth, and the three morph passes (Eq. 9-14).
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "core/model/mesh_regions.h"
#include "core/regions/face_regions.h"
#include "core/shape/landmark_morph.h"
#include "core/shape/landmark_targets.h"
#include "core/shape/region_weights.h"

namespace headcast {

class FaceModel;
class HeadDatabase;

struct ShapeParams {
  WeightParams weights;
  MorphParams morph;
  bool apply_morph = true;  // off: the stitched blend only (for evaluation)
};

struct ShapeResult {
  std::vector<float> vertices;                        // V*3, cm, model frame
  std::array<RegionWeights, kNumRegions> matches;     // per region (Region order)
  LandmarkTargets targets;                            // F_i and the estimated camera
  double seconds_regions = 0, seconds_blend = 0, seconds_morph = 0;
};

class ShapeReconstructor {
 public:
  ShapeReconstructor(const FaceModel& model, const HeadDatabase& db, ShapeParams params = {});

  // One frontal image (BGR or grey) with its 68 landmarks. Throws Error on bad input.
  ShapeResult reconstruct(const cv::Mat& image, const Landmarks2d& landmarks,
                          const PoseIntrinsics& intrinsics) const;

  const MeshRegions& regions() const { return regions_; }
  const ShapeParams& params() const { return params_; }
  const HeadDatabase& database() const { return db_; }

 private:
  const FaceModel& model_;
  const HeadDatabase& db_;
  ShapeParams params_;
  MeshRegions regions_;
};

}  // namespace headcast
