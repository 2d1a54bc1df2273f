#include "tools/eval/surrey_model.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "tools/eval/eval_random.h"
#include "tools/eval/fixture_paths.h"

namespace headcast::eval {
namespace {

SurreyLandmark parse_kind(const std::string& kind, const std::string& path, int id) {
  if (kind == "fixed") return SurreyLandmark::kFixed;
  if (kind == "contour_right") return SurreyLandmark::kContourRight;
  if (kind == "contour_left") return SurreyLandmark::kContourLeft;
  if (kind == "undefined") return SurreyLandmark::kUndefined;
  throw Error(path + ": landmark " + std::to_string(id) + " has an unknown kind '" + kind + "'");
}

}  // namespace

SurreyModel SurreyModel::load(const std::string& dir) {
  constexpr long V = kNumVertices, K = kNumComponents, T = kNumTriangles;
  SurreyModel m;
  m.mean_ = read_raw_array<float>(dir + "/mean.f32", V * 3);
  m.basis_ = read_raw_array<float>(dir + "/basis.f32", V * 3 * K);
  m.eigenvalues_ = read_raw_array<float>(dir + "/eigenvalues.f32", K);
  m.triangles_ = read_raw_array<int32_t>(dir + "/triangles.i32", T * 3);
  m.uv_ = read_raw_array<float>(dir + "/uv.f32", V * 2);
  for (int32_t v : m.triangles_)
    if (v < 0 || v >= V) throw Error(dir + "/triangles.i32: a vertex index is out of range");
  for (float e : m.eigenvalues_)
    if (!(e > 0)) throw Error(dir + "/eigenvalues.f32: an eigenvalue is not positive");

  const std::string path = dir + "/ibug68_to_vertex.txt";
  std::ifstream in(path);
  if (!in) throw Error("cannot open " + path);
  std::array<bool, 68> seen{};
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    int id = 0, vertex = 0;
    std::string kind;
    if (!(row >> id >> vertex >> kind) || id < 1 || id > 68 || vertex < -1 || vertex >= V)
      throw Error(path + ": malformed row '" + line + "'");
    const SurreyLandmark k = parse_kind(kind, path, id);
    if ((k == SurreyLandmark::kFixed) != (vertex >= 0))
      throw Error(path + ": landmark " + std::to_string(id) + " is '" + kind + "' with vertex " +
                  std::to_string(vertex));
    m.landmark_vertex_[id - 1] = vertex;
    m.landmark_kind_[id - 1] = k;
    seen[id - 1] = true;
  }
  for (int i = 0; i < 68; ++i)
    if (!seen[i]) throw Error(path + ": landmark " + std::to_string(i + 1) + " is missing");
  return m;
}

SurreyModel SurreyModel::load_fixture() { return load(fixture_path("sfm")); }

std::vector<float> SurreyModel::sample_mm(const std::vector<float>& alpha) const {
  if (alpha.size() > static_cast<size_t>(kNumComponents))
    throw Error("surrey model: " + std::to_string(alpha.size()) +
                " coefficients given, the model has " + std::to_string(kNumComponents));
  std::vector<double> scaled(alpha.size());
  for (size_t k = 0; k < alpha.size(); ++k)
    scaled[k] = alpha[k] * std::sqrt(double(eigenvalues_[k]));
  std::vector<float> x(mean_);
  for (size_t r = 0; r < x.size(); ++r) {
    const float* row = basis_.data() + r * kNumComponents;
    double s = 0;
    for (size_t k = 0; k < scaled.size(); ++k) s += row[k] * scaled[k];
    x[r] += static_cast<float>(s);
  }
  return x;
}

std::vector<float> SurreyModel::uv_obj() const {
  std::vector<float> uv(uv_);
  for (size_t i = 1; i < uv.size(); i += 2) uv[i] = 1.f - uv[i];
  return uv;
}

std::vector<float> sample_surrey_coefficients(uint64_t seed, double truncate_sd) {
  EvalRandom rng(seed);
  std::vector<float> alpha(SurreyModel::kNumComponents);
  for (float& a : alpha) a = static_cast<float>(rng.truncated_normal(truncate_sd));
  return alpha;
}

std::vector<float> surrey_to_model_cm(const std::vector<float>& mm) {
  std::vector<float> cm(mm.size());
  for (size_t i = 0; i < mm.size(); ++i) cm[i] = 0.1f * mm[i];
  return cm;
}

}  // namespace headcast::eval
