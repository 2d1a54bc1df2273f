// Shape reconstruction against the default 217-head database (no face detection: the
// landmarks are the exact projections of a held-out head), the fits on the default
// landmarker's points of an evaluation head, and loading the database cache.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <unistd.h>

#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/fitting/landmark_fit.h"
#include "core/landmarks/landmarker.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/shape/shape_methods.h"
#include "core/shape/shape_reconstructor.h"
#include "tools/eval/eval_scenes.h"

namespace headcast {
namespace {

struct Fixture {
  FaceModel model = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  HeadDatabase db = HeadDatabase::build(model, sample_database_heads(model, 217, 20190217));
  std::string cache = "/tmp/headcast-bench-db-" + std::to_string(::getpid()) + ".hcdb";
  HeadRender query;
  std::vector<FaceView> views;  // the query head at yaw 0, -30, +30
  MeshIctCorrespondence dense_table =
      MeshIctCorrespondence::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/mediapipe/ict_correspondence.txt");
  Fixture() {
    db.save(cache);
    // A head that is not in the database, seen by a 640x480 camera.
    HeadRenderSetup setup;
    setup.width = 640;
    setup.height = 480;
    setup.horizontal_fov_deg = 50;
    setup.distance_cm = 55;
    const std::vector<float> head = sample_database_heads(model, 1, 4242)[0].vertices;
    query = render_head(model, head, setup, visible_surface_mask(model));
    for (double yaw : {0.0, -30.0, 30.0}) {
      setup.rotation.yaw_deg = yaw;
      const HeadRender r = render_head(model, head, setup, visible_surface_mask(model));
      views.push_back(FaceView::of_points(r.image, r.landmarks, {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy}));
      views.back().landmarks.jaw_follows_outline = false;  // the vertices' projections
      // The 468 mesh points too (the table's points projected), for dense-fit.
      for (const Eigen::Vector3d& p : dense_table.points(head)) {
        const Eigen::Vector2d q = r.camera.project(p);
        views.back().landmarks.mesh468.emplace_back(float(q.x()), float(q.y()), 0.f);
      }
    }
  }
  ~Fixture() { std::remove(cache.c_str()); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ReconstructShape217(benchmark::State& state) {
  Fixture& f = fixture();
  const ShapeReconstructor rec(f.model, f.db);
  const PoseIntrinsics k{f.query.camera.fx, f.query.camera.fy, f.query.camera.cx, f.query.camera.cy};
  double regions = 0, blend = 0, morph = 0;
  for (auto _ : state) {
    ShapeResult r = rec.reconstruct(f.query.image, f.query.landmarks, k);
    regions += r.seconds_regions;
    blend += r.seconds_blend;
    morph += r.seconds_morph;
    benchmark::DoNotOptimize(r.vertices.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["regions_ms"] = 1e3 * regions / n;
  state.counters["blend_ms"] = 1e3 * blend / n;
  state.counters["morph_ms"] = 1e3 * morph / n;
}
BENCHMARK(BM_ReconstructShape217)->Unit(benchmark::kMillisecond);

// Every shape method of `headcast reconstruct --method` on the three views (the fits use
// all three; mean and regions the frontal one; dense-fit the 468 points of each).
void BM_ShapeMethod(benchmark::State& state) {
  Fixture& f = fixture();
  const ShapeReconstructor rec(f.model, f.db);
  LandmarkFitter fitter(f.model);
  fitter.use_dense_points(f.dense_table);
  const ShapeMethods methods(rec, fitter);
  const ShapeMethod method = static_cast<ShapeMethod>(state.range(0));
  state.SetLabel(shape_method_name(method));
  for (auto _ : state) {
    MethodShape r = methods.reconstruct(method, f.views);
    benchmark::DoNotOptimize(r.vertices.data());
  }
}
BENCHMARK(BM_ShapeMethod)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

// robust-fit (4), dense-fit (5) and photo-fit (6) as the product runs them: on the default landmarker's
// points of the three standard views of a textured evaluation head (tools/eval, in-model,
// tuning seed), where the turned views' jaw follows the outline and the expression gate
// decides per view. The exact projections above are fixed vertices, so they take neither
// path.
void BM_ShapeMethodOnDetectedViews(benchmark::State& state) {
  Fixture& f = fixture();
  static const std::vector<FaceView> views = [&] {
    std::unique_ptr<LandmarkDetector> detector = make_landmark_detector(kDefaultLandmarker);
    const std::vector<eval::EvalSubject> subjects = eval::in_model_subjects(f.model, *detector, 1, 555);
    std::vector<FaceView> out;
    for (const eval::EvalStill& still : eval::standard_views(subjects.front())) {
      const std::vector<FaceLandmarks> faces = detector->detect(still.frame.image);
      if (faces.empty()) continue;
      FaceView v;
      v.image = still.frame.image;
      v.landmarks = faces.front();
      v.intrinsics = still.frame.intrinsics;
      out.push_back(std::move(v));
    }
    return out;
  }();
  if (views.size() != 3) {
    state.SkipWithError("the landmarker did not find the face in all three views");
    return;
  }
  LandmarkFitter fitter(f.model);
  fitter.use_dense_points(f.dense_table);
  const ShapeMethods methods(fitter);
  const ShapeMethod method = static_cast<ShapeMethod>(state.range(0));
  state.SetLabel(shape_method_name(method));
  for (auto _ : state) {
    MethodShape r = methods.reconstruct(method, views);
    benchmark::DoNotOptimize(r.vertices.data());
  }
}
BENCHMARK(BM_ShapeMethodOnDetectedViews)->DenseRange(4, 6)->Unit(benchmark::kMillisecond);

void BM_LoadDatabase217(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    HeadDatabase db = HeadDatabase::load(f.cache, f.model);
    benchmark::DoNotOptimize(db.all_vertices());
  }
}
BENCHMARK(BM_LoadDatabase217)->Unit(benchmark::kMillisecond);

void BM_LoadFaceModel(benchmark::State& state) {
  for (auto _ : state) {
    FaceModel m = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
    benchmark::DoNotOptimize(m.neutral().data());
  }
}
BENCHMARK(BM_LoadFaceModel)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace headcast

BENCHMARK_MAIN();
