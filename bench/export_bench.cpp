// Exporting the default head: GLB encoding (53 sparse morph targets and an already encoded
// 2048x2048 JPEG, the case a client download hits; target <= 30 ms on one thread),
// building the export mesh from a shape, and the OBJ text.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/io/glb_writer.h"
#include "core/io/obj_writer.h"

namespace headcast {
namespace {

struct Fixture {
  FaceModel model = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  ExportMesh mesh = build_export_mesh(model, model.neutral());
  Fixture() {
    // Skin colour with pore-scale noise: compresses like a real face texture (~1.5 MB).
    cv::Mat img(2048, 2048, CV_8UC3, cv::Scalar(120, 150, 205));
    cv::Mat noise(img.size(), CV_8SC3);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, 0, 12);
    cv::add(img, noise, img, cv::noArray(), CV_8UC3);
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
    attach_texture(mesh, "skin", {"image/jpeg", std::move(jpeg)});
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_EncodeGlbDefaultHead(benchmark::State& state) {
  const ExportMesh& mesh = fixture().mesh;
  size_t bytes = 0;
  for (auto _ : state) {
    std::vector<uint8_t> glb = encode_glb(mesh);
    bytes = glb.size();
    benchmark::DoNotOptimize(glb.data());
  }
  state.counters["glb_MB"] = bytes / 1e6;
}
BENCHMARK(BM_EncodeGlbDefaultHead)->Unit(benchmark::kMillisecond);

void BM_BuildExportMesh(benchmark::State& state) {
  const FaceModel& model = fixture().model;
  for (auto _ : state) {
    ExportMesh m = build_export_mesh(model, model.neutral());
    benchmark::DoNotOptimize(m.positions.data());
  }
}
BENCHMARK(BM_BuildExportMesh)->Unit(benchmark::kMillisecond);

void BM_WriteObj(benchmark::State& state) {
  const std::string path = "/tmp/headcast-bench-" + std::to_string(::getpid()) + ".obj";
  for (auto _ : state) write_obj(path, fixture().mesh);
  for (const char* suffix : {".obj", ".mtl", "_tex0.jpg"})
    std::remove(path.substr(0, path.size() - 4).append(suffix).c_str());
}
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace headcast

BENCHMARK_MAIN();
