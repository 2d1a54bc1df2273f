// Measures the shape pipeline's free constants (METHOD.md: region sizes, sigma_i, the
// three k, the single-match threshold) on held-out heads: heads sampled with another
// seed than the database's, rendered at 640x480 with a photo-like camera and 1 px of
// landmark noise. Prints one markdown table row per variant: the mean face-area vertex
// error (mm) against the truth, and the same for the mean head. docs/EVALUATION.md
// quotes its output.
//
//   shape_sweep [--queries N] [--quick]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>

#include "core/database/head_database.h"
#include "tools/eval/shape_error.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"

using namespace headcast;

namespace {

struct Query {
  std::vector<float> truth;
  HeadRender render;
};


double evaluate(const FaceModel& model, const HeadDatabase& db, const std::vector<Query>& queries,
                const ShapeParams& params) {
  const ShapeReconstructor rec(model, db, params);
  double total = 0;
  for (const Query& q : queries) {
    const PoseIntrinsics k{q.render.camera.fx, q.render.camera.fy, q.render.camera.cx, q.render.camera.cy};
    total += face_error_mm(rec.regions(), rec.reconstruct(q.render.image, q.render.landmarks, k).vertices, q.truth);
  }
  return total / queries.size();
}

}  // namespace

int main(int argc, char** argv) {
  int num_queries = 24;
  bool quick = false, db_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--queries") && i + 1 < argc) num_queries = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--db-only")) db_only = true;
  }
  const FaceModel model = FaceModel::load_default();
  const auto mask = visible_surface_mask(model);
  // Held-out heads: another seed than the database's 20190217.
  std::vector<Query> queries;
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 1.f);
  HeadRenderSetup setup;
  setup.width = 640;
  setup.height = 480;
  setup.horizontal_fov_deg = 50;
  setup.distance_cm = 55;
  for (auto& head : sample_database_heads(model, num_queries, 777)) {
    Query q;
    q.truth = std::move(head.vertices);
    q.render = render_head(model, q.truth, setup, mask);
    for (auto& p : q.render.landmarks) p += cv::Point2f(noise(rng), noise(rng));
    queries.push_back(std::move(q));
  }
  const auto db_heads = sample_database_heads(model, 217, 20190217);
  const HeadDatabase db = HeadDatabase::build(model, db_heads);
  {
    const std::vector<float> mean = db.mean_head();
    const MeshRegions regions = compute_mesh_regions(model);
    double e = 0;
    for (const Query& q : queries) e += face_error_mm(regions, mean, q.truth);
    std::printf("| mean head (floor) | %.3f |\n", e / queries.size());
  }
  auto row = [&](const std::string& name, const HeadDatabase& d, const ShapeParams& p) {
    std::printf("| %s | %.3f |\n", name.c_str(), evaluate(model, d, queries, p));
    std::fflush(stdout);
  };
  ShapeParams base;
  row("defaults", db, base);
  if (!db_only) {
  {
    ShapeParams p = base;
    p.apply_morph = false;
    row("no morph (blend + stitch only)", db, p);
  }
  for (double ratio : {1.0, 1.25, 2.0, 1e9}) {
    ShapeParams p = base;
    p.weights.single_match_ratio = ratio;
    row("single-match ratio " + (ratio > 1e8 ? std::string("inf (always 3)") : std::to_string(ratio).substr(0, 4)), db, p);
  }
  for (auto k : {std::array<float, 3>{1.f, 0.5f, 0.25f}, std::array<float, 3>{4.f, 2.f, 1.f},
                 std::array<float, 3>{2.f, 2.f, 2.f}}) {
    ShapeParams p = base;
    p.morph.k = k;
    char name[64];
    std::snprintf(name, sizeof(name), "k = (%.2g, %.2g, %.2g)", k[0], k[1], k[2]);
    row(name, db, p);
  }
  for (float scale : {0.7f, 1.4f}) {
    ShapeParams p = base;
    for (float& s : p.morph.sigma) s *= scale;
    for (float& m : p.morph.max_sigma) m *= scale;
    char name[64];
    std::snprintf(name, sizeof(name), "all sigma_i x %.1f", scale);
    row(name, db, p);
  }
  }
  if (quick) return 0;
  // Region image sizes need a database of their own.
  for (float f : {0.5f, 1.5f}) {
    DatabaseParams dp;
    for (cv::Size& s : dp.regions.sizes) s = cv::Size(std::max(8, int(s.width * f)), std::max(8, int(s.height * f)));
    const HeadDatabase d = HeadDatabase::build(model, db_heads, dp);
    char name[64];
    std::snprintf(name, sizeof(name), "region images x %.1f", f);
    row(name, d, base);
  }
  for (float margin : {0.02f, 0.05f, 0.10f, 0.15f, 0.20f}) {
    DatabaseParams dp;
    dp.regions.margin = margin;
    const HeadDatabase d = HeadDatabase::build(model, db_heads, dp);
    row("region margin " + std::to_string(margin).substr(0, 4), d, base);
  }
  return 0;
}
