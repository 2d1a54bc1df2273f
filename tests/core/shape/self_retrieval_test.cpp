// The paper's own experiment (section 3), measured: faces of heads that are in the
// database are reconstructed from a frontal render, and the method should pick those
// very heads and rebuild them far more closely than the mean head.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/database/head_database.h"
#include "tools/eval/shape_error.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"

namespace headcast {
namespace {


TEST(SelfRetrieval, DatabaseHeadsAreFoundAndRebuiltFarBetterThanTheMeanHead) {
  const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  const HeadDatabase db = HeadDatabase::build(model, sample_database_heads(model, 217, 20190217));
  const ShapeReconstructor reconstructor(model, db);
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  const std::vector<float> mean = db.mean_head();
  // The query is not the database render: another image size, field of view, distance,
  // a slightly turned and tilted head, and 1 px of landmark noise.
  HeadRenderSetup setup;
  setup.width = 640;
  setup.height = 480;
  setup.horizontal_fov_deg = 50;
  setup.distance_cm = 55;
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 1.f);

  const int kQueries = 12;
  int regions_found = 0, queries_mostly_found = 0;
  double err_rec = 0, err_mean = 0;
  for (int q = 0; q < kQueries; ++q) {
    const int head = (q * 37 + 5) % db.num_heads();
    const std::vector<float> truth(db.head_vertices(head), db.head_vertices(head) + 3 * model.num_vertices());
    setup.rotation = {3.0 * std::sin(q), 2.0 * std::cos(q), 2.0 * std::sin(2 * q)};
    HeadRender render = render_head(model, truth, setup, mask);
    for (auto& p : render.landmarks) p += cv::Point2f(noise(rng), noise(rng));
    const PoseIntrinsics k{render.camera.fx, render.camera.fy, render.camera.cx, render.camera.cy};
    const ShapeResult res = reconstructor.reconstruct(render.image, render.landmarks, k);
    int found = 0;
    for (int r = 0; r < kNumRegions; ++r) found += res.matches[r].heads[0] == head;
    regions_found += found;
    queries_mostly_found += found >= 3;
    const double e_rec = face_error_mm(reconstructor.regions(), res.vertices, truth.data());
    const double e_mean = face_error_mm(reconstructor.regions(), mean, truth.data());
    err_rec += e_rec;
    err_mean += e_mean;
    std::printf("head %3d: top match in %d/4 regions; face error %.2f mm (mean head %.2f mm)\n", head, found, e_rec,
                e_mean);
  }
  std::printf("self-retrieval over %d queries: %d/%d region top matches; mean face error %.2f mm, mean head %.2f mm\n",
              kQueries, regions_found, 4 * kQueries, err_rec / kQueries, err_mean / kQueries);
  EXPECT_GE(queries_mostly_found, kQueries * 3 / 4);
  EXPECT_LT(err_rec, 0.5 * err_mean);
}

}  // namespace
}  // namespace headcast
