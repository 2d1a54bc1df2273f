#pragma once
// The head database of the paper (section 2.1): N heads of the model's topology, each
// rendered frontally and cut into the four region images, with the per-region
// similarity models (PCA, SSIM references, LBP+PCA) precomputed. Saved as one binary
// cache that loads with a few large reads.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/render/head_render.h"
#include "core/regions/face_regions.h"
#include "core/regions/image_metrics.h"

namespace headcast {

class FaceModel;

enum class RegionMetric : uint8_t { kPca = 0, kSsim = 1, kLbp = 2 };
const char* metric_name(RegionMetric m);

struct DatabaseParams {
  RegionImageParams regions;
  HeadRenderSetup render;
  // Paper 2.3: rest of face PCA, nose and mouth SSIM, eyes LBP (Region order).
  std::array<RegionMetric, kNumRegions> metrics = {RegionMetric::kPca, RegionMetric::kSsim,
                                                   RegionMetric::kLbp, RegionMetric::kSsim};
  double pca_variance_kept = 0.98;  // components kept by the region PCAs
  int pca_max_components = 80;
  int lbp_cells_x = 6, lbp_cells_y = 2;  // LBP histogram grid over the eye region
};

struct DatabaseHead {
  std::string name;
  std::vector<float> vertices;  // V*3, cm
};

struct RegionModel {
  RegionMetric metric = RegionMetric::kPca;
  std::vector<cv::Mat> images;  // one CV_32F region image per head
  PcaModel pca;                 // over the images (kPca) or their LBP histograms (kLbp)
  std::vector<SsimImage> ssim;  // kSsim: the images with their local statistics (not stored)
};

class HeadDatabase {
 public:
  // Renders every head, cuts and models its regions. Progress goes to `log` if given.
  static HeadDatabase build(const FaceModel& model, std::vector<DatabaseHead> heads,
                            const DatabaseParams& params = {},
                            void (*log)(int done, int total) = nullptr);
  // Throws Error if the file is missing, corrupt, or was built for another face model.
  static HeadDatabase load(const std::string& path, const FaceModel& model);
  void save(const std::string& path) const;

  int num_heads() const { return static_cast<int>(names_.size()); }
  int num_vertices() const { return num_vertices_; }
  const std::string& name(int i) const { return names_.at(i); }
  const float* head_vertices(int i) const { return vertex_data_ + static_cast<size_t>(i) * num_vertices_ * 3; }
  const float* all_vertices() const { return vertex_data_; }
  // The mean of the database heads (the "mean head" baseline).
  std::vector<float> mean_head() const;
  const DatabaseParams& params() const { return params_; }
  const CanonicalFace& canonical() const { return canonical_; }
  const RegionModel& region(Region r) const { return regions_[static_cast<int>(r)]; }

  // The region images of a face in an image, cut exactly as the database's own.
  RegionImages region_images(const cv::Mat& image, const Landmarks2d& landmarks) const;
  // E_1..E_n of one region for a query region image (paper section 2.3).
  std::vector<double> region_errors(Region r, const cv::Mat& region_image) const;

 private:
  int num_vertices_ = 0;
  uint64_t model_fingerprint_ = 0;
  DatabaseParams params_;
  CanonicalFace canonical_;
  std::vector<std::string> names_;
  // Head vertices: owned (built) or in place inside the mapped cache file (loaded).
  std::vector<float> vertices_;
  std::shared_ptr<const void> storage_;
  const float* vertex_data_ = nullptr;
  std::array<RegionModel, kNumRegions> regions_;
};

// A fingerprint of the model's neutral and topology: a cache built for another model
// (or another version of it) is refused.
uint64_t model_fingerprint(const FaceModel& model);

// The default database: 217 heads sampled from the ICT identity modes (head_sampler.h).
std::vector<DatabaseHead> sample_database_heads(const FaceModel& model, int count, uint64_t seed);

}  // namespace headcast
