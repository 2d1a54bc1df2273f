#include "core/landmarks/mesh_ict_correspondence.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/paths.h"

namespace headcast {

MeshIctCorrespondence MeshIctCorrespondence::load(const std::string& path_in) {
  const std::string path =
      path_in.empty() ? data_path("mediapipe/ict_correspondence.txt") : path_in;
  std::ifstream in(path);
  if (!in) throw Error("468-point ICT correspondence not found: " + path);
  MeshIctCorrespondence c;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    Entry e;
    double snap = 0;
    if (!(s >> e.vertices[0] >> e.vertices[1] >> e.vertices[2] >> e.weights[0] >> e.weights[1] >>
          e.weights[2] >> snap))
      throw Error(path + ":" + std::to_string(line_no) + ": expected 'a b c wa wb wc snap_mm'");
    const double sum = e.weights[0] + e.weights[1] + e.weights[2];
    if (!(std::abs(sum - 1) < 1e-3))
      throw Error(path + ":" + std::to_string(line_no) + ": weights do not sum to 1");
    for (int v : e.vertices) {
      if (v < 0) throw Error(path + ":" + std::to_string(line_no) + ": negative vertex index");
      c.max_vertex_ = std::max(c.max_vertex_, v);
    }
    c.entries_.push_back(e);
  }
  if (c.entries_.size() != 468)
    throw Error(path + ": " + std::to_string(c.entries_.size()) + " entries, expected 468");
  return c;
}

std::vector<Eigen::Vector3d> MeshIctCorrespondence::points(const std::vector<float>& shape) const {
  if (int(shape.size() / 3) <= max_vertex_)
    throw Error("shape has " + std::to_string(shape.size() / 3) +
                " vertices; the 468-point correspondence needs the ICT topology");
  std::vector<Eigen::Vector3d> out;
  out.reserve(entries_.size());
  for (const Entry& e : entries_) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int v = e.vertices[k];
      p += e.weights[k] * Eigen::Vector3d(shape[3 * v], shape[3 * v + 1], shape[3 * v + 2]);
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace headcast
