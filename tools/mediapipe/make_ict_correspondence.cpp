// Makes data/mediapipe/ict_correspondence_geometric.txt: where each of MediaPipe's 468 face-mesh
// points lies on the ICT face model's surface, as a triangle of ICT vertices and
// barycentric weights, so the 468 points can be placed on any ICT shape (identity,
// expression) by the same weights (core/landmarks/mesh_ict_correspondence.h). It is the
// starting point of the table headcast uses, data/mediapipe/ict_correspondence.txt, which
// tools/mediapipe/calibrate_ict_correspondence.cpp learns from renders.
//
// Made once from the two neutral geometries:
//   1. a similarity (rotation, scale, translation; Umeyama) takes MediaPipe's canonical
//      face (data/mediapipe/canonical_face.obj, cm) onto the ICT neutral, fitted on the 51
//      points both name (iBUG 18-68 through core/landmarks/mesh_ibug68.h and the ICT's
//      landmark vertices; the jaw 1-17 is left out, its vertices are placed differently in
//      the two models);
//   2. ICP over all 468 points: each aligned canonical point is snapped to the nearest point
//      of the ICT face skin (sub-geometry kFace, exactly: tools/eval/closest_point.h), the
//      similarity is refitted to those snapped points, kIcpIterations times (the 51 sparse
//      anchors leave a 3 mm residual; the whole surface pins scale, tilt and depth better);
//   3. the final snap gives each point its triangle and barycentric weights.
// Prints the alignment's residuals and the snap distances (also written per line).
//
// Usage: make_ict_correspondence OUT.txt
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/common/paths.h"
#include "core/landmarks/mesh_ibug68.h"
#include "core/model/face_model.h"
#include "tools/eval/closest_point.h"
#include "tools/mediapipe/triangle_math.h"

using namespace headcast;

namespace {

constexpr int kIcpIterations = 30;

std::vector<Eigen::Vector3d> read_obj_vertices(const std::string& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> v;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    Eigen::Vector3d p;
    s >> p.x() >> p.y() >> p.z();
    v.push_back(p);
  }
  return v;
}

using mediapipe_tools::barycentric;
using mediapipe_tools::vertex;

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_ict_correspondence OUT.txt\n");
    return 2;
  }
  const FaceModel model = FaceModel::load_default();
  const std::vector<Eigen::Vector3d> canon =
      read_obj_vertices(data_path("mediapipe/canonical_face.obj"));
  if (canon.size() != 468) {
    std::fprintf(stderr, "canonical_face.obj: %zu vertices, expected 468\n", canon.size());
    return 1;
  }
  const std::vector<float>& neutral = model.neutral();

  Eigen::Matrix3Xd from(3, 51), to(3, 51);
  for (int i = 17; i < 68; ++i) {
    from.col(i - 17) = canon[kMeshToIbug68[i]];
    to.col(i - 17) = vertex(neutral, model.landmark_vertices()[i]);
  }
  Eigen::Matrix4d t = Eigen::umeyama(from, to, true);
  auto aligned = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
  };
  double rms = 0;
  for (int k = 0; k < 51; ++k) rms += (aligned(from.col(k)) - to.col(k)).squaredNorm();
  std::printf("similarity on iBUG 18-68: scale %.4f, RMS residual %.3f mm\n",
              t.topLeftCorner<3, 3>().col(0).norm(), 10 * std::sqrt(rms / 51));

  eval::TriangleMesh skin;
  for (int i = 0; i < model.num_vertices(); ++i) skin.vertices.push_back(vertex(neutral, i));
  std::vector<std::array<int, 3>> corners;
  for (int tri = 0; tri < model.num_triangles(); ++tri) {
    if (model.geometry_of_polygon(model.triangle_polygon()[tri]) != kFace) continue;
    const int* c = &model.triangles()[3 * tri];
    skin.triangles.push_back({c[0], c[1], c[2]});
  }
  const eval::ClosestPointTree tree(skin);

  Eigen::Matrix3Xd all(3, 468), snapped(3, 468);
  for (int i = 0; i < 468; ++i) all.col(i) = canon[i];
  for (int it = 0; it < kIcpIterations; ++it) {
    double sq = 0;
    for (int i = 0; i < 468; ++i) {
      const eval::ClosestHit hit = tree.closest(aligned(canon[i]));
      snapped.col(i) = hit.point;
      sq += hit.distance_sq;
    }
    if (it == 0 || it == kIcpIterations - 1)
      std::printf("ICP iteration %d: RMS snap %.3f mm\n", it, 10 * std::sqrt(sq / 468));
    t = Eigen::umeyama(all, snapped, true);
  }

  std::ofstream out(argv[1]);
  out << "# MediaPipe face-mesh point i (line i) on the ICT face model: ICT vertices a b c and\n"
         "# barycentric weights wa wb wc; the last column is the snap distance in mm on the\n"
         "# neutral. Made by tools/mediapipe/make_ict_correspondence.cpp; do not edit.\n";
  std::vector<double> snaps;
  for (int i = 0; i < 468; ++i) {
    const Eigen::Vector3d p = aligned(canon[i]);
    const eval::ClosestHit hit = tree.closest(p);
    const auto& tri = skin.triangles[hit.triangle];
    const Eigen::Vector3d w =
        barycentric(hit.point, skin.vertices[tri[0]], skin.vertices[tri[1]], skin.vertices[tri[2]]);
    char line[200];
    std::snprintf(line, sizeof line, "%d %d %d %.6f %.6f %.6f %.3f\n", tri[0], tri[1], tri[2], w[0],
                  w[1], w[2], 10 * std::sqrt(hit.distance_sq));
    out << line;
    snaps.push_back(10 * std::sqrt(hit.distance_sq));
  }
  std::sort(snaps.begin(), snaps.end());
  std::printf("snap distance: median %.2f mm, 90th percentile %.2f mm, largest %.2f mm\n",
              snaps[234], snaps[421], snaps.back());
  return out ? 0 : 1;
}
