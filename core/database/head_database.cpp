#include "core/database/head_database.h"

#include <opencv2/imgproc.hpp>

#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "core/common/mapped_file.h"
#include "core/database/byte_stream.h"
#include "core/database/head_sampler.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {

constexpr char kMagic[8] = {'H', 'C', 'A', 'S', 'T', 'D', 'B', '\0'};
constexpr uint32_t kVersion = 2;

Eigen::VectorXf vectorise(const cv::Mat& img) {
  cv::Mat c = img.isContinuous() ? img : img.clone();
  return Eigen::Map<const Eigen::VectorXf>(c.ptr<float>(), c.total());
}

Eigen::VectorXf features(const RegionModel& rm, const cv::Mat& img, const DatabaseParams& p) {
  if (rm.metric == RegionMetric::kLbp) return lbp_histograms(img, p.lbp_cells_x, p.lbp_cells_y);
  return vectorise(img);
}

void put_pca(ByteWriter& w, const PcaModel& m) {
  w.put<int64_t>(m.components.rows());
  w.put<int64_t>(m.components.cols());
  w.put<int64_t>(m.scores.rows());
  w.put_array(m.mean.data(), m.mean.size());
  w.put_array(m.components.data(), m.components.size());
  w.put_array(m.scores.data(), m.scores.size());
}

PcaModel get_pca(ByteReader& r) {
  PcaModel m;
  const int64_t k = r.get<int64_t>(), d = r.get<int64_t>(), n = r.get<int64_t>();
  if (k < 0 || d < 0 || n < 0 || k > 4096 || d > (1 << 22) || n > (1 << 20)) r.corrupt();
  m.mean.resize(d);
  m.components.resize(k, d);
  m.scores.resize(n, k);
  r.get_into(m.mean.data(), d);
  r.get_into(m.components.data(), k * d);
  r.get_into(m.scores.data(), n * k);
  return m;
}

void put_params(ByteWriter& w, const DatabaseParams& p) {
  const RegionImageParams& rp = p.regions;
  w.put<int32_t>(rp.canonical_size);
  for (const cv::Size& s : rp.sizes) w.put<int32_t>(s.width), w.put<int32_t>(s.height);
  w.put<float>(rp.margin);
  w.put<float>(rp.normalised_mean);
  w.put<float>(rp.normalised_std);
  for (RegionMetric m : p.metrics) w.put<uint8_t>(static_cast<uint8_t>(m));
  w.put<int32_t>(p.lbp_cells_x);
  w.put<int32_t>(p.lbp_cells_y);
  w.put<int32_t>(p.render.width);
  w.put<int32_t>(p.render.height);
  w.put<double>(p.render.horizontal_fov_deg);
  w.put<double>(p.render.distance_cm);
}

DatabaseParams get_params(ByteReader& r) {
  DatabaseParams p;
  RegionImageParams& rp = p.regions;
  rp.canonical_size = r.get<int32_t>();
  for (cv::Size& s : rp.sizes) {
    s.width = r.get<int32_t>();
    s.height = r.get<int32_t>();
    if (s.width <= 0 || s.height <= 0 || s.width > 4096 || s.height > 4096) r.corrupt();
  }
  rp.margin = r.get<float>();
  rp.normalised_mean = r.get<float>();
  rp.normalised_std = r.get<float>();
  for (RegionMetric& m : p.metrics) {
    const uint8_t v = r.get<uint8_t>();
    if (v > 2) r.corrupt();
    m = static_cast<RegionMetric>(v);
  }
  p.lbp_cells_x = r.get<int32_t>();
  p.lbp_cells_y = r.get<int32_t>();
  p.render.width = r.get<int32_t>();
  p.render.height = r.get<int32_t>();
  p.render.horizontal_fov_deg = r.get<double>();
  p.render.distance_cm = r.get<double>();
  if (rp.canonical_size <= 0 || rp.canonical_size > 4096 || p.lbp_cells_x <= 0 || p.lbp_cells_y <= 0) r.corrupt();
  return p;
}

}  // namespace

const char* metric_name(RegionMetric m) {
  switch (m) {
    case RegionMetric::kPca: return "pca";
    case RegionMetric::kSsim: return "ssim";
    case RegionMetric::kLbp: return "lbp";
  }
  return "?";
}

uint64_t model_fingerprint(const FaceModel& m) {
  uint64_t h = hash_bytes(reinterpret_cast<const uint8_t*>(m.neutral().data()), m.neutral().size() * sizeof(float));
  h ^= hash_bytes(reinterpret_cast<const uint8_t*>(m.triangles().data()), m.triangles().size() * sizeof(int32_t)) * 31;
  return h;
}

std::vector<DatabaseHead> sample_database_heads(const FaceModel& model, int count, uint64_t seed) {
  HeadSamplerParams sp;
  sp.count = count;
  sp.seed = seed;
  sp.modes = model.num_identity_modes();
  const auto coeffs = sample_identity_coefficients(sp);
  std::vector<DatabaseHead> heads;
  heads.reserve(count);
  for (int i = 0; i < count; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "ict-%03d", i);
    heads.push_back({name, model.shape(coeffs[i])});
  }
  return heads;
}

HeadDatabase HeadDatabase::build(const FaceModel& model, std::vector<DatabaseHead> heads,
                                 const DatabaseParams& params, void (*log)(int, int)) {
  if (heads.size() < 3) throw Error("a head database needs at least 3 heads, got " + std::to_string(heads.size()));
  HeadDatabase db;
  db.params_ = params;
  db.num_vertices_ = model.num_vertices();
  db.model_fingerprint_ = model_fingerprint(model);
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  // The canonical frame comes from the model's neutral head seen by the database camera.
  db.canonical_ = make_canonical_face(render_head(model, model.neutral(), params.render, mask).landmarks,
                                      params.regions);
  const int n = static_cast<int>(heads.size());
  db.vertices_.reserve(static_cast<size_t>(n) * db.num_vertices_ * 3);
  for (int r = 0; r < kNumRegions; ++r) db.regions_[r].metric = params.metrics[r];
  for (int i = 0; i < n; ++i) {
    if (static_cast<int>(heads[i].vertices.size()) != db.num_vertices_ * 3)
      throw Error("head '" + heads[i].name + "' has " + std::to_string(heads[i].vertices.size() / 3) +
                  " vertices; the model has " + std::to_string(db.num_vertices_));
    const HeadRender render = render_head(model, heads[i].vertices, params.render, mask);
    const RegionImages regions = extract_region_images(render.image, render.landmarks, db.canonical_, params.regions);
    for (int r = 0; r < kNumRegions; ++r) db.regions_[r].images.push_back(regions.images[r]);
    db.names_.push_back(heads[i].name);
    db.vertices_.insert(db.vertices_.end(), heads[i].vertices.begin(), heads[i].vertices.end());
    std::vector<float>().swap(heads[i].vertices);
    if (log != nullptr) log(i + 1, n);
  }
  db.vertex_data_ = db.vertices_.data();
  for (int r = 0; r < kNumRegions; ++r) {
    RegionModel& rm = db.regions_[r];
    if (rm.metric == RegionMetric::kSsim) {
      for (const cv::Mat& img : rm.images) rm.ssim.emplace_back(img);
      continue;
    }
    const Eigen::VectorXf f0 = features(rm, rm.images[0], params);
    Eigen::MatrixXf samples(n, f0.size());
    for (int i = 0; i < n; ++i) samples.row(i) = features(rm, rm.images[i], params).transpose();
    rm.pca = PcaModel::fit(samples, params.pca_variance_kept, params.pca_max_components);
  }
  return db;
}

RegionImages HeadDatabase::region_images(const cv::Mat& image, const Landmarks2d& landmarks) const {
  return extract_region_images(image, landmarks, canonical_, params_.regions);
}

std::vector<double> HeadDatabase::region_errors(Region r, const cv::Mat& img) const {
  const RegionModel& rm = regions_[static_cast<int>(r)];
  if (rm.metric == RegionMetric::kSsim) {
    const SsimQuery q(img);
    std::vector<double> e(rm.ssim.size());
    for (size_t i = 0; i < rm.ssim.size(); ++i) e[i] = 1.0 - q.against(rm.ssim[i]);
    return e;
  }
  return rm.pca.score_distances(features(rm, img, params_));
}

std::vector<float> HeadDatabase::mean_head() const {
  const size_t n3 = static_cast<size_t>(num_vertices_) * 3;
  std::vector<double> acc(n3, 0.0);
  for (int i = 0; i < num_heads(); ++i) {
    const float* h = head_vertices(i);
    for (size_t k = 0; k < n3; ++k) acc[k] += h[k];
  }
  std::vector<float> out(n3);
  for (size_t k = 0; k < n3; ++k) out[k] = static_cast<float>(acc[k] / num_heads());
  return out;
}

void HeadDatabase::save(const std::string& path) const {
  ByteWriter w;
  w.put<uint32_t>(static_cast<uint32_t>(num_heads()));
  w.put<uint32_t>(static_cast<uint32_t>(num_vertices_));
  w.put<uint64_t>(model_fingerprint_);
  put_params(w, params_);
  w.put_array(&canonical_.landmarks[0].x, 68 * 2);
  for (const cv::Rect2f& rc : canonical_.rects) w.put(rc.x), w.put(rc.y), w.put(rc.width), w.put(rc.height);
  for (const auto& n : names_) w.put_string(n);
  w.put_array(vertex_data_, static_cast<size_t>(num_heads()) * num_vertices_ * 3);
  for (int r = 0; r < kNumRegions; ++r) {
    const RegionModel& rm = regions_[r];
    for (const cv::Mat& img : rm.images) {
      const cv::Mat c = img.clone();
      w.put_array(c.ptr<float>(), c.total());
    }
    if (rm.metric != RegionMetric::kSsim) put_pca(w, rm.pca);
  }
  ByteWriter file;
  file.raw(kMagic, sizeof(kMagic));
  file.put<uint32_t>(kVersion);
  file.put<uint32_t>(0);  // reserved: keeps the payload 8-byte aligned in the file
  file.put<uint64_t>(w.bytes().size());
  file.put<uint64_t>(hash_bytes(w.bytes().data(), w.bytes().size()));
  file.raw(w.bytes().data(), w.bytes().size());
  write_file_atomic(path, file.bytes().data(), file.bytes().size());
}

HeadDatabase HeadDatabase::load(const std::string& path, const FaceModel& model) {
  const auto file = MappedFile::open(path);
  const uint8_t* bytes = file->data();
  ByteReader head(bytes, file->size(), path);
  if (file->size() < sizeof(kMagic) || std::memcmp(bytes, kMagic, sizeof(kMagic)) != 0)
    throw Error("'" + path + "' is not a headcast database cache (bad magic)");
  char magic[sizeof(kMagic)];
  head.raw(magic, sizeof(magic));
  const uint32_t version = head.get<uint32_t>();
  if (version != kVersion)
    throw Error("database cache '" + path + "' has format version " + std::to_string(version) + ", this build reads " +
                std::to_string(kVersion) + "; rebuild it with `headcast db build`");
  head.get<uint32_t>();  // reserved
  const uint64_t size = head.get<uint64_t>();
  const uint64_t hash = head.get<uint64_t>();
  const size_t offset = sizeof(kMagic) + 4 + 4 + 8 + 8;
  if (size != file->size() - offset) head.corrupt();
  if (hash_bytes(bytes + offset, size) != hash) head.corrupt();

  ByteReader r(bytes + offset, size, path);
  HeadDatabase db;
  const uint32_t n = r.get<uint32_t>();
  db.num_vertices_ = static_cast<int>(r.get<uint32_t>());
  db.model_fingerprint_ = r.get<uint64_t>();
  if (db.num_vertices_ != model.num_vertices() || db.model_fingerprint_ != model_fingerprint(model))
    throw Error("database cache '" + path + "' was built for another face model; rebuild it with `headcast db build`");
  if (n < 3 || n > 100000) r.corrupt();
  db.params_ = get_params(r);
  db.canonical_.size = db.params_.regions.canonical_size;
  r.get_into(&db.canonical_.landmarks[0].x, 68 * 2);
  for (cv::Rect2f& rc : db.canonical_.rects) {
    rc.x = r.get<float>();
    rc.y = r.get<float>();
    rc.width = r.get<float>();
    rc.height = r.get<float>();
  }
  for (uint32_t i = 0; i < n; ++i) db.names_.push_back(r.get_string());
  db.vertex_data_ = r.view_array<float>(static_cast<size_t>(n) * db.num_vertices_ * 3);
  db.storage_ = file;
  for (int k = 0; k < kNumRegions; ++k) {
    RegionModel& rm = db.regions_[k];
    rm.metric = db.params_.metrics[k];
    const cv::Size s = db.params_.regions.sizes[k];
    for (uint32_t i = 0; i < n; ++i) {
      // In place in the map (read-only: nothing writes region images after the build).
      const float* pixels = r.view_array<float>(static_cast<size_t>(s.area()));
      rm.images.emplace_back(s, CV_32F, const_cast<float*>(pixels));
    }
    if (rm.metric != RegionMetric::kSsim) {
      rm.pca = get_pca(r);
      if (rm.pca.scores.rows() != n) r.corrupt();
    } else {
      for (const cv::Mat& img : rm.images) rm.ssim.emplace_back(img);
    }
  }
  if (!r.at_end()) r.corrupt();
  return db;
}

}  // namespace headcast
