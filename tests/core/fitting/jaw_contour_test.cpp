// In a turned view a 2D detector puts the jaw points of the side turned away on the face's
// visible outline, not on fixed vertices: the fit matches them to the model's occluding
// contour (LandmarkFitParams::TurnedJaw::kContour, issue 10).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/database/head_database.h"
#include "core/fitting/landmark_fit.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"
#include "core/shape/shape_methods.h"
#include "tests/core/shape/exact_views.h"
#include "tests/core/shape/face_distance.h"

namespace headcast {
namespace {

constexpr int kNarrowFaceLast = 6705;  // ICT narrow face area: vertices 0..6705

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

TEST(JawContour, EachCheekPointHasAHorizontalLineFromItsVertexInwards) {
  const LandmarkFitter fitter(model());
  const std::vector<float>& x = model().neutral();
  for (int i = 0; i < 17; ++i) {
    SCOPED_TRACE("landmark " + std::to_string(i + 1));
    const std::vector<int> line = fitter.jaw_contour_candidates(i);
    if (i >= 6 && i <= 10) {
      EXPECT_TRUE(line.empty()) << "the chin keeps its fixed vertex";
      continue;
    }
    ASSERT_GE(line.size(), 8u) << "a line across the cheek, not a point";
    const int own = model().landmark_vertices()[i];
    EXPECT_EQ(line.front(), own);
    for (int v : line) {
      EXPECT_LE(v, kNarrowFaceLast);
      EXPECT_GT(x[3 * v] * x[3 * own], 0) << "vertex " << v << " is on the other side";
      EXPECT_LE(std::abs(x[3 * v]), std::abs(x[3 * own]) + 1e-6);
      EXPECT_GE(std::abs(x[3 * v]), 0.5 * std::abs(x[3 * own]) - 1e-6);
      EXPECT_LE(std::abs(x[3 * v + 1] - x[3 * own + 1]), 0.3 + 1e-6);
    }
  }
}

using testing::mean_face_distance_mm;

// The head's exact views (0, -30, +30 degrees), with the jaw points of the side turned
// away in each turned view moved onto the face's silhouette: on the landmark's image row,
// the outermost pixel of the rendered narrow face. The silhouette comes from the
// rasterizer, independently of the fit's candidate lines.
std::vector<FaceView> silhouette_views(const std::vector<float>& shape, int* moved) {
  std::vector<FaceView> views = testing::exact_views(model(), shape, visible_surface_mask(model()));
  std::vector<uint8_t> narrow(model().num_triangles(), 0);
  const std::vector<int32_t>& tri = model().triangles();
  for (int f = 0; f < model().num_triangles(); ++f)
    narrow[f] = tri[3 * f] <= kNarrowFaceLast && tri[3 * f + 1] <= kNarrowFaceLast &&
                tri[3 * f + 2] <= kNarrowFaceLast;
  for (FaceView& v : views) v.landmarks.jaw_follows_outline = true;  // as a detector's
  const double yaws[3] = {0, -30, 30};                               // exact_views' order
  for (int v = 1; v < 3; ++v) {
    const HeadRender r = render_head(model(), shape, testing::exact_view_setup(yaws[v]), narrow);
    cv::Mat gray;
    cv::cvtColor(r.image, gray, cv::COLOR_BGR2GRAY);
    for (int i = 0; i < 17; ++i) {
      if (i >= 6 && i <= 10) continue;
      const float side = shape[3 * model().landmark_vertices()[i]] > 0 ? 1.f : -1.f;
      const Eigen::Vector3d outward = r.camera.R.col(0) * side;
      if (outward.z() <= 0) continue;  // the side turned towards the camera
      cv::Point2f& p = views[v].landmarks.points[i];
      const int row = static_cast<int>(std::lround(p.y));
      const int step = outward.x() > 0 ? 1 : -1;  // image direction of "outwards"
      int last = -1;
      for (int c = static_cast<int>(p.x); c >= 0 && c < gray.cols; c += step)
        if (gray.at<uchar>(row, c) > 0) last = c;
      if (last < 0) {
        ADD_FAILURE() << "landmark " << i + 1 << " is not on the rendered face";
        continue;
      }
      p.x = static_cast<float>(last + 0.5);
      ++*moved;
    }
  }
  return views;
}

// Three held-out heads (far from the mean: the mean head is 2.93 mm off). Measured
// 2026-12-24, mean over the heads: the silhouette points as contour correspondences 1.847 mm,
// the turned views' jaw dropped 2.000 mm; with the near side matched instead of the far one
// (a flipped sign) 1.967 mm.
TEST(JawContour, SilhouettePointsOfTurnedViewsImproveTheShape) {
  const LandmarkFitter fitter(model());
  ShapeMethodParams contour;  // the product's: kContour
  ShapeMethodParams drop;
  drop.robust.turned_jaw = LandmarkFitParams::TurnedJaw::kDrop;
  ASSERT_EQ(contour.robust.turned_jaw, LandmarkFitParams::TurnedJaw::kContour);
  const ShapeMethods with(fitter, contour), without(fitter, drop);
  double e_with = 0, e_without = 0, e_mean = 0;
  const auto heads = sample_database_heads(model(), 3, 2026);
  for (const auto& head : heads) {
    int moved = 0;
    const std::vector<FaceView> views = silhouette_views(head.vertices, &moved);
    EXPECT_EQ(moved, 12) << "six points of each turned view lie on the far cheek";
    e_mean += mean_face_distance_mm(head.vertices, model().neutral()) / heads.size();
    e_with += mean_face_distance_mm(head.vertices,
                                    with.reconstruct(ShapeMethod::kRobustFit, views).vertices);
    e_without += mean_face_distance_mm(
        head.vertices, without.reconstruct(ShapeMethod::kRobustFit, views).vertices);
  }
  e_with /= heads.size();
  e_without /= heads.size();
  std::printf(
      "surface error: contour correspondences %.3f mm, turned jaw dropped %.3f mm, mean head "
      "%.3f mm\n",
      e_with, e_without, e_mean);
  EXPECT_LT(e_with, 0.95 * e_without);
}

// Where the jaw points are fixed places on the face (the mesh landmarker's face oval), the
// fit must not treat them as an outline.
TEST(JawContour, FixedJawPointsAreNotMatchedToTheContour) {
  const LandmarkFitter fitter(model());
  const ShapeMethods with(fitter);
  ShapeMethodParams drop;
  drop.robust.turned_jaw = LandmarkFitParams::TurnedJaw::kDrop;
  const ShapeMethods without(fitter, drop);
  const auto heads = sample_database_heads(model(), 1, 2026);
  int moved = 0;
  std::vector<FaceView> views = silhouette_views(heads.front().vertices, &moved);
  for (FaceView& v : views) v.landmarks.jaw_follows_outline = false;
  const std::vector<float> a = with.reconstruct(ShapeMethod::kRobustFit, views).vertices;
  const std::vector<float> b = without.reconstruct(ShapeMethod::kRobustFit, views).vertices;
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace headcast
