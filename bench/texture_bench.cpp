// Texture creation (core/texture): a 2048 x 2048 face tile from three 640x480 views
// (frontal, +30, -30 degrees yaw; a face at 55 cm through a 40 degree lens has about the
// pixels per centimetre of a 720p webcam's), one thread, for both methods; with the photo
// part at the adaptive work size (the default) and forced to full size. Also the one-time
// setup (TextureBuilder), the JPEG/PNG encoding of the result, and the alignment of the
// views' cameras that comes before a build.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/shape/landmark_targets.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/hair.h"
#include "core/texture/image_band.h"
#include "core/texture/texture_builder.h"
#include "core/texture/texture_encoding.h"
#include "core/texture/texture_evaluation.h"
#include "core/texture/view_alignment.h"

namespace headcast {
namespace {

struct Fixture {
  FaceModel model = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  std::vector<float> head = sample_database_heads(model, 1, 4242)[0].vertices;
  std::vector<TextureView> views;
  Fixture() {
    SkinRecipe truth;
    truth.base = cv::Vec3b(105, 135, 185);
    truth.freckles = 3000;
    const cv::Mat texture = make_skin_texture(face_uv_layout(model, 2048), truth);
    for (double yaw : {0.0, 30.0, -30.0}) {
      const Camera cam = Camera::looking_at_head(640, 480, 40, 55, face_centre(model, head), {yaw, 0, 0});
      TextureView v;
      v.image = render_textured_head(model, head, texture, cam, RenderOptions{});
      for (int i = 0; i < kNumLandmarks; ++i) {
        const int vi = model.landmark_vertices()[i];
        const Eigen::Vector2d p = cam.project(Eigen::Vector3d(head[3 * vi], head[3 * vi + 1], head[3 * vi + 2]));
        v.landmarks[i] = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
      }
      const LandmarkTargets t = landmark_targets(head, model.landmark_vertices(), v.landmarks,
                                                 {cam.fx, cam.fy, cam.cx, cam.cy}, cam.width, cam.height);
      v.camera = t.camera;
      v.yaw_deg = t.rotation.yaw_deg;
      views.push_back(v);
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void run_build(benchmark::State& state, TextureMethod method, bool full_size, bool exposure = true, bool hair = true) {
  Fixture& f = fixture();
  TextureParams p;
  p.method = method;
  p.compensate_exposure = exposure;
  p.hair.enabled = hair;
  if (full_size) p.min_texels_per_pixel = 0;
  const TextureBuilder builder(f.model, p);
  double exposure_s = 0, views = 0, texels = 0, compose = 0;
  for (auto _ : state) {
    TextureResult r = builder.build(f.head, f.views);
    benchmark::DoNotOptimize(r.face_bgr.data);
    exposure_s += r.seconds_exposure;
    views += r.seconds_views;
    texels += r.seconds_texels;
    compose += r.seconds_compose;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["exposure_ms"] = 1e3 * exposure_s / n;
  state.counters["views_ms"] = 1e3 * views / n;
  state.counters["texels_ms"] = 1e3 * texels / n;
  state.counters["compose_ms"] = 1e3 * compose / n;
  state.counters["work_size"] = builder.work_size(f.views);
}

void BM_TextureProjective(benchmark::State& s) { run_build(s, TextureMethod::kProjective, false); }
void BM_TextureProjectiveFullSize(benchmark::State& s) { run_build(s, TextureMethod::kProjective, true); }
void BM_TexturePaper(benchmark::State& s) { run_build(s, TextureMethod::kPaper, false); }
void BM_TexturePaperFullSize(benchmark::State& s) { run_build(s, TextureMethod::kPaper, true); }
// The default without exposure compensation (exposure_compensation.h), for its cost.
void BM_TextureProjectiveNoExposure(benchmark::State& s) { run_build(s, TextureMethod::kProjective, false, false); }
// Without the hair detection (hair.h; the bench's head is bald, so nothing is painted).
void BM_TextureProjectiveNoHair(benchmark::State& s) { run_build(s, TextureMethod::kProjective, false, true, false); }
BENCHMARK(BM_TextureProjective)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TextureProjectiveNoExposure)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TextureProjectiveNoHair)->Unit(benchmark::kMillisecond);

// Painting found hair into a 2048 face tile and the 256 head tile (hair.h), the hairline
// 7 cm above the face centre at the front.
void BM_HairPaint(benchmark::State& state) {
  Fixture& f = fixture();
  const FaceUvLayout layout = face_uv_layout(f.model, 2048);
  HairEstimate h;
  h.found = true;
  h.front_y_cm = static_cast<float>(face_centre(f.model, f.head).y() + 7);
  h.front_z_cm = static_cast<float>(face_centre(f.model, f.head).z() + 2);
  const cv::Mat strands = hair_strands(256, 0.12f);
  const cv::Mat alpha(2048, 2048, CV_8U, cv::Scalar(0));
  const cv::Mat face0(2048, 2048, CV_8UC3, cv::Scalar(105, 135, 185)), head0(256, 256, CV_8UC3, cv::Scalar(105, 135, 185));
  cv::Mat face, head;
  for (auto _ : state) {
    state.PauseTiming();
    face0.copyTo(face);
    head0.copyTo(head);
    state.ResumeTiming();
    paint_hair(f.model, layout, hair_weights(f.model, f.head, h, HairParams{}), cv::Vec3b(30, 42, 60), strands,
               alpha, face, head);
    benchmark::DoNotOptimize(face.data);
  }
}
BENCHMARK(BM_HairPaint)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TextureProjectiveFullSize)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TexturePaper)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TexturePaperFullSize)->Unit(benchmark::kMillisecond);

void BM_TextureBuilderSetup(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    TextureBuilder b(f.model, TextureParams{});
    benchmark::DoNotOptimize(b.average_texture().data);
  }
}
BENCHMARK(BM_TextureBuilderSetup)->Unit(benchmark::kMillisecond);

// The side views' cameras aligned on the frontal view (view_alignment.h), which
// AvatarBuilder runs before every texture build: part of the texture step's budget.
void BM_ViewAlignment(benchmark::State& state) {
  Fixture& f = fixture();
  int points = 0;
  for (auto _ : state) {
    std::vector<TextureView> views = f.views;
    const ViewAlignment a = align_view_cameras(f.model, f.head, views, 0);
    points = a.points[1] + a.points[2];
    benchmark::DoNotOptimize(views.data());
  }
  state.counters["points"] = points;
}
BENCHMARK(BM_ViewAlignment)->Unit(benchmark::kMillisecond);

// The head's z-buffer in one 640x480 view (depth_buffer.h), over the whole image (the
// projective texture's) and inside the landmarks' box (the photometric fits' and the
// exposure solve's): the rasteriser every texture pass and photo-fit share.
void BM_RenderDepth(benchmark::State& state) {
  Fixture& f = fixture();
  static const std::vector<int32_t> triangles = visible_triangles(f.model);
  const MeshView mesh{f.head.data(), f.model.num_vertices(), triangles.data(),
                      static_cast<int>(triangles.size() / 3), nullptr, nullptr};
  const TextureView& v = f.views[static_cast<size_t>(state.range(0))];
  const bool window = state.range(1) != 0;
  const cv::Rect box = window ? landmark_window(v.image.size(), v.landmarks, 8)
                              : cv::Rect(0, 0, v.image.cols, v.image.rows);
  cv::Mat depth;
  for (auto _ : state) {
    render_depth(mesh, v.camera, box, depth);
    benchmark::DoNotOptimize(depth.data);
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "frontal" : "side") +
                 (window ? ", landmark window" : ", whole view"));
}
BENCHMARK(BM_RenderDepth)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMicrosecond);

void BM_EncodeTexture(benchmark::State& state) {
  Fixture& f = fixture();
  static const TextureResult r = TextureBuilder(f.model, TextureParams{}).build(f.head, f.views);
  const bool png = state.range(0) != 0;
  size_t bytes = 0;
  for (auto _ : state) bytes = encode_texture(r.face_bgr, png, 90).size();
  state.counters["MB"] = bytes / 1e6;
  state.SetLabel(png ? "png" : "jpeg q90");
}
BENCHMARK(BM_EncodeTexture)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace headcast

// One thread, as the target asks: OpenCV's own worker threads are turned off.
int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
