// Packs the ICT Face Model from shared/facemodel/ict into headcast's data/ict:
// the float32 identity and expression deltas become int16 with one scale per mode
// (q = round(delta / scale), scale = max|delta| / 32767), everything else is copied.
// Prints the largest quantisation error in millimetres, which data/ict/HEADCAST.md quotes.
//
//   pack_ict_model SRC_DIR DST_DIR
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/common/binary_io.h"
#include "core/common/error.h"

namespace fs = std::filesystem;
using headcast::read_raw_array;
using headcast::write_file_atomic;

namespace {

// Quantises `modes` arrays of n floats each; returns the largest absolute error (cm).
double quantise(const std::vector<float>& src, size_t modes, size_t n, std::vector<int16_t>& q,
                std::vector<float>& scales) {
  q.resize(src.size());
  scales.resize(modes);
  double worst = 0;
  for (size_t k = 0; k < modes; ++k) {
    const float* d = src.data() + k * n;
    float maxabs = 0;
    for (size_t i = 0; i < n; ++i) maxabs = std::max(maxabs, std::fabs(d[i]));
    const float scale = maxabs > 0 ? maxabs / 32767.f : 1.f;
    scales[k] = scale;
    for (size_t i = 0; i < n; ++i) {
      const long r = std::lround(d[i] / scale);
      q[k * n + i] = static_cast<int16_t>(std::max(-32767L, std::min(32767L, r)));
      worst = std::max(worst, std::fabs(static_cast<double>(q[k * n + i]) * scale - d[i]));
    }
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SRC_ICT_DIR DST_DIR\n", argv[0]);
    return 2;
  }
  const std::string src = argv[1], dst = argv[2];
  try {
    fs::create_directories(dst);
    const auto neutral = read_raw_array<float>(src + "/neutral.f32");
    const size_t n = neutral.size();
    struct Pack { const char* in; const char* out; const char* scale; };
    for (const Pack& p : {Pack{"identity.f32", "identity.i16", "identity_scale.f32"},
                          Pack{"expression.f32", "expression.i16", "expression_scale.f32"}}) {
      const auto deltas = read_raw_array<float>(src + "/" + p.in);
      const size_t modes = deltas.size() / n;
      std::vector<int16_t> q;
      std::vector<float> scales;
      const double worst_cm = quantise(deltas, modes, n, q, scales);
      write_file_atomic(dst + "/" + p.out, q.data(), q.size() * sizeof(int16_t));
      write_file_atomic(dst + "/" + p.scale, scales.data(), scales.size() * sizeof(float));
      std::printf("%s: %zu modes, largest per-value quantisation error %.6f mm\n", p.in, modes,
                  worst_cm * 10.0);
    }
    for (const char* name :
         {"neutral.f32", "poly_offsets.i32", "poly_vertex.i32", "poly_uv.i32", "triangles.i32",
          "triangle_uv.i32", "triangle_polygon.i32", "uv.f32", "uv_vertex.i32", "symmetry.i32",
          "rigid_vertices.i32", "fitting_vertices.i32", "geometry_ranges.txt", "landmarks68.txt",
          "jawline_substitutes.txt", "jawline_extended.txt", "expression_names.txt", "LICENSE",
          "CREDITS.md", "README.md"}) {
      fs::copy_file(src + "/" + name, dst + "/" + name, fs::copy_options::overwrite_existing);
      fs::permissions(dst + "/" + name, fs::perms::owner_read | fs::perms::owner_write |
                                            fs::perms::group_read | fs::perms::others_read);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pack_ict_model: %s\n", e.what());
    return 1;
  }
  return 0;
}
