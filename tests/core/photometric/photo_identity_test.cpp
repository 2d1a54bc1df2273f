// The photometric identity fit (core/photometric/photo_identity.h): a head that is not in
// the database, with a detailed skin texture, rendered at yaw 0 and +-30 degrees; the
// landmarks are its exact projections plus a detector's noise. From the same landmark fit,
// the photo-consistency of the views must bring the shape closer to the truth than the
// landmarks alone can.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "core/common/error.h"
#include "core/fitting/landmark_fit.h"
#include "core/photometric/photo_identity.h"
#include "core/photometric/view_cameras.h"
#include "core/shape/shape_methods.h"
#include "core/texture/image_band.h"
#include "core/texture/view_alignment.h"
#include "tests/core/shape/face_distance.h"
#include "tests/core/texture/synthetic_views.h"

namespace headcast {
namespace {

struct Scene {
  test::SyntheticHead head = test::synthetic_head(1024);
  std::vector<TextureView> rendered =
      test::render_views(head, {{0, 0, 0}, {30, 0, 0}, {-30, 0, 0}}, head.truth);
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// The views as a detector would give them: each landmark moved by Gaussian noise of sd_px
// (seeded), the renders' intrinsics.
std::vector<FaceView> detected_views(double sd_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, static_cast<float>(sd_px));
  std::vector<FaceView> out;
  for (const TextureView& v : scene().rendered) {
    Landmarks2d points = v.landmarks;
    for (cv::Point2f& p : points) p += cv::Point2f(noise(rng), noise(rng));
    out.push_back(
        FaceView::of_points(v.image, points, {v.camera.fx, v.camera.fy, v.camera.cx, v.camera.cy}));
  }
  return out;
}

// Measured 2026-12-24 (mean head 2.90 mm): robust-fit 1.84-1.97 mm, photo-fit 0.91-0.96 of
// it over these seeds. The scene's lights move with the camera, as a booth's do while the
// head turns, so the shading differs between the views; with a larger weight than the
// product's the photo term alone would pull the shape the wrong way here (weight 0.2:
// 2.3 mm), which is why it only refines the landmark fit.
TEST(PhotoIdentity, ThePhotosBringTheShapeCloserThanTheLandmarksAlone) {
  const LandmarkFitter fitter(test::ict_model());
  const ShapeMethods methods(fitter);  // the product's parameters
  double ratio_sum = 0;
  const unsigned seeds[] = {1, 2, 3};
  for (unsigned seed : seeds) {
    const std::vector<FaceView> views = detected_views(1.5, seed);
    const double landmarks_mm = testing::mean_face_distance_mm(
        scene().head.truth, methods.reconstruct(ShapeMethod::kRobustFit, views).vertices);
    const double photo_mm = testing::mean_face_distance_mm(
        scene().head.truth, methods.reconstruct(ShapeMethod::kPhotoFit, views).vertices);
    std::printf("seed %u: face distance to the truth robust-fit %.3f mm, photo-fit %.3f mm\n", seed,
                landmarks_mm, photo_mm);
    EXPECT_LT(photo_mm, landmarks_mm) << "seed " << seed;
    EXPECT_LT(photo_mm, 1.85) << "seed " << seed;
    ratio_sum += photo_mm / landmarks_mm;
  }
  EXPECT_LT(ratio_sum / 3, 0.96);
}

// photo-fit hands the alignment's cache to the photometric steps: they must give what they
// give without it, and leave the cache's supports as the alignment made them (its masks
// are shared pixels, and the steps cut the inner face from theirs).
TEST(PhotoIdentity, TheAlignmentsCacheChangesNothingAndIsNotWrittenTo) {
  const FaceModel& m = test::ict_model();
  const LandmarkFitter fitter(m);
  const std::vector<FaceView> views = detected_views(1.5, 1);
  const LandmarkFitResult fit = fitter.fit(views, ShapeMethodParams::robust_fit_params());
  const std::vector<float> x = fitter.shape(fit.coeffs);
  std::vector<TextureView> placed;
  for (const FaceView& v : views) placed.push_back(texture_view(v, x, m));
  ViewSamplingCache cache;
  align_view_cameras(m, x, placed, 0, {}, &cache);
  const std::vector<int32_t> tris = visible_triangles(m);
  const MeshView mesh{x.data(), m.num_vertices(), tris.data(), static_cast<int>(tris.size() / 3),
                      nullptr,  nullptr};
  std::vector<cv::Mat> regions_before;
  for (const TextureView& v : placed)
    regions_before.push_back(cache.support(v, mesh).region.clone());
  const PhotoIdentityResult with =
      refine_identity_photometric(m, fitter, fit, x, placed, {}, &cache);
  const PhotoIdentityResult without = refine_identity_photometric(m, fitter, fit, x, placed);
  EXPECT_EQ(with.coeffs, without.coeffs);
  EXPECT_EQ(with.points, without.points);
  EXPECT_GT(with.points, 1000);
  for (size_t k = 0; k < placed.size(); ++k)
    EXPECT_EQ(cv::norm(cache.support(placed[k], mesh).region, regions_before[k], cv::NORM_INF), 0)
        << "view " << k << "'s cached region was written to";
}

TEST(PhotoIdentity, OneViewOrNoInformationChangesNothingOrIsAnError) {
  const LandmarkFitter fitter(test::ict_model());
  const std::vector<FaceView> views = detected_views(1.5, 1);
  LandmarkFitParams p = ShapeMethodParams::robust_fit_params();
  const LandmarkFitResult fit = fitter.fit(views, p);
  const std::vector<float> x = fitter.shape(fit.coeffs);
  const std::vector<TextureView> one = {texture_view(views[0], x, test::ict_model())};
  EXPECT_EQ(refine_identity_photometric(test::ict_model(), fitter, fit, x, one).coeffs, fit.coeffs);
  LandmarkFitResult bare = fit;
  bare.information.resize(0, 0);
  EXPECT_THROW(refine_identity_photometric(test::ict_model(), fitter, bare, x, one), Error);
  EXPECT_THROW(refine_identity_photometric(test::ict_model(), fitter, fit, {1.f, 2.f, 3.f}, one),
               Error);
}

}  // namespace
}  // namespace headcast
