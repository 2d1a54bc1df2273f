// Makes data/mediapipe/ict_correspondence.txt, the table headcast uses: each of MediaPipe's
// 468 face-mesh points of the geometric table (data/mediapipe/ict_correspondence_geometric.txt)
// re-placed on the ICT face where the network actually puts it, learnt from renders of ICT
// heads whose surface is known.
//
// Why: the geometric table (make_ict_correspondence.cpp) aligns MediaPipe's canonical face
// to the ICT neutral, but the network's points on a real image are not exactly the canonical
// face's: on the head-turn renders the dense pose reads every head tilted 3 degrees down,
// and a fit to the 468 points through that table is no better than the average head
// (docs/EVALUATION.md). Those are systematic offsets, the same on every head, so they can be
// measured once:
//   1. training heads: in-model subjects (ICT identities with random expressions, photo
//      textures; tools/eval/eval_scenes.h) from a seed of their own, never the evaluation's
//      (777 held out, 555 tuning);
//   2. each head rendered at yaw -30..30 (steps of 10) and pitch -8, 0, 8 degrees; the mesh
//      landmarker's 468 points detected;
//   3. each detected point traced back onto the head's true surface through the true camera
//      (the front-most skin triangle under the pixel), which gives a triangle and barycentric
//      weights of the ICT topology; the same weights on the ICT neutral give that
//      observation's place on the neutral. Left out: face-oval points in views turned more
//      than 10 degrees (they follow the outline there, as the fits treat them), and points
//      whose present place is hidden in the view (the network guesses those);
//   4. a point's new place is the median of its observations on the neutral (per axis),
//      snapped to the neutral's face skin.
// Prints how far the points moved; the last column of the table is that move (mm).
//
// Usage: calibrate_ict_correspondence OUT.txt [--subjects N (24)] [--seed S (9001)]
// (about 20 s on 2 cores; deterministic).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/paths.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/landmarker.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "tools/eval/closest_point.h"
#include "tools/mediapipe/triangle_math.h"
#include "tools/eval/eval_scenes.h"

using namespace headcast;

namespace {

struct ProjectedTriangle {
  std::array<int, 3> v;
};

// The front-most triangle of `tris` under image point q in this view, with q's
// barycentric weights in it (perspective-correct: the weights of the 3D point the ray hits).
struct SurfaceHit {
  int triangle = -1;
  double depth = 0;
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();
};

SurfaceHit trace(const Eigen::Vector2d& q, const std::vector<ProjectedTriangle>& tris,
                 const std::vector<Eigen::Vector2d>& px, const std::vector<double>& depth) {
  SurfaceHit best;
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& v = tris[t].v;
    const Eigen::Vector2d &a = px[v[0]], &b = px[v[1]], &c = px[v[2]];
    if (q.x() < std::min({a.x(), b.x(), c.x()}) || q.x() > std::max({a.x(), b.x(), c.x()}) ||
        q.y() < std::min({a.y(), b.y(), c.y()}) || q.y() > std::max({a.y(), b.y(), c.y()}))
      continue;
    const double den = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
    if (std::abs(den) < 1e-12) continue;
    const double l0 = ((b.y() - c.y()) * (q.x() - c.x()) + (c.x() - b.x()) * (q.y() - c.y())) / den;
    const double l1 = ((c.y() - a.y()) * (q.x() - c.x()) + (a.x() - c.x()) * (q.y() - c.y())) / den;
    const double l2 = 1 - l0 - l1;
    if (l0 < 0 || l1 < 0 || l2 < 0) continue;
    // Screen-space weights to the surface's: divide by depth and renormalise.
    Eigen::Vector3d w(l0 / depth[v[0]], l1 / depth[v[1]], l2 / depth[v[2]]);
    w /= w.sum();
    const double z = w[0] * depth[v[0]] + w[1] * depth[v[1]] + w[2] * depth[v[2]];
    if (best.triangle < 0 || z < best.depth) best = {static_cast<int>(t), z, w};
  }
  return best;
}

using mediapipe_tools::barycentric;
using mediapipe_tools::vertex;

double median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
  return x[x.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: calibrate_ict_correspondence OUT.txt [--subjects N] [--seed S]\n");
    return 2;
  }
  int n_subjects = 24;
  uint64_t seed = 9001;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--subjects")
      n_subjects = std::stoi(argv[i + 1]);
    else if (a == "--seed")
      seed = std::stoull(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option '%s' (use --subjects N, --seed S)\n", a.c_str());
      return 2;
    }
  }
  if (seed == 777 || seed == 555) {
    std::fprintf(stderr, "seed %llu is the evaluation's (777 held out, 555 tuning): pick another\n",
                 static_cast<unsigned long long>(seed));
    return 2;
  }
  const FaceModel model = FaceModel::load_default();
  const MeshIctCorrespondence table =
      MeshIctCorrespondence::load(data_path("mediapipe/ict_correspondence_geometric.txt"));
  const auto detector = make_mesh_landmark_detector();
  const std::vector<eval::EvalSubject> subjects =
      eval::in_model_subjects(model, *detector, n_subjects, seed);

  std::vector<ProjectedTriangle> skin;
  for (int t = 0; t < model.num_triangles(); ++t) {
    if (model.geometry_of_polygon(model.triangle_polygon()[t]) != kFace) continue;
    const int* c = &model.triangles()[3 * t];
    skin.push_back({{c[0], c[1], c[2]}});
  }
  const std::vector<float>& neutral = model.neutral();
  std::vector<std::array<std::vector<double>, 3>> obs(468);
  int views = 0, found = 0;
  for (const eval::EvalSubject& s : subjects) {
    const std::vector<float>& x = s.mesh.vertices_cm;
    const std::vector<Eigen::Vector3d> present = table.points(x);
    for (double yaw : {-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0})
      for (double pitch : {-8.0, 0.0, 8.0}) {
        const eval::EvalFrame f = s.render({yaw, pitch, 0});
        ++views;
        const std::vector<FaceLandmarks> faces = detector->detect(f.image);
        if (faces.empty() || faces.front().mesh468.size() != 468) continue;
        ++found;
        const int V = model.num_vertices();
        std::vector<Eigen::Vector2d> px(V);
        std::vector<double> depth(V);
        for (int v = 0; v < V; ++v) {
          const Eigen::Vector3d c = f.camera.to_camera(vertex(x, v));
          depth[v] = c.z();
          px[v] = {f.camera.fx * c.x() / c.z() + f.camera.cx,
                   f.camera.fy * c.y() / c.z() + f.camera.cy};
        }
        for (int i = 0; i < 468; ++i) {
          if (is_face_oval_point(i) && std::abs(yaw) > 10) continue;
          // The point's present place must be in sight, or the network only guessed it.
          const Eigen::Vector3d pc = f.camera.to_camera(present[i]);
          const SurfaceHit front = trace(f.camera.project(present[i]), skin, px, depth);
          if (front.triangle < 0 || pc.z() > front.depth + 0.3) continue;
          const cv::Point3f& m = faces.front().mesh468[i];
          const SurfaceHit hit = trace({m.x, m.y}, skin, px, depth);
          if (hit.triangle < 0) continue;
          const auto& v = skin[hit.triangle].v;
          const Eigen::Vector3d on_neutral = hit.weights[0] * vertex(neutral, v[0]) +
                                             hit.weights[1] * vertex(neutral, v[1]) +
                                             hit.weights[2] * vertex(neutral, v[2]);
          for (int a = 0; a < 3; ++a) obs[i][a].push_back(on_neutral[a]);
        }
      }
    std::fprintf(stderr, "%s: %d of %d views with a face so far\n", s.name.c_str(), found, views);
  }

  eval::TriangleMesh mesh;
  for (int i = 0; i < model.num_vertices(); ++i) mesh.vertices.push_back(vertex(neutral, i));
  for (const auto& t : skin) mesh.triangles.push_back(t.v);
  const eval::ClosestPointTree tree(mesh);
  const std::vector<Eigen::Vector3d> before = table.points(neutral);

  std::ofstream out(argv[1]);
  out << "# MediaPipe face-mesh point i (line i) on the ICT face model: ICT vertices a b c and\n"
         "# barycentric weights wa wb wc; the last column is how far (mm, on the neutral) the\n"
         "# calibration moved the point from the geometric table. Made by\n"
         "# tools/mediapipe/calibrate_ict_correspondence.cpp (seed "
      << seed << ", " << n_subjects << " heads, " << found << " views); do not edit.\n";
  std::vector<double> moves;
  std::vector<std::pair<double, int>> largest;
  int kept = 0;
  for (int i = 0; i < 468; ++i) {
    Eigen::Vector3d p = before[i];
    if (obs[i][0].size() >= 10) {
      p = {median(obs[i][0]), median(obs[i][1]), median(obs[i][2])};
      ++kept;
    }
    const eval::ClosestHit hit = tree.closest(p);
    const auto& tri = mesh.triangles[hit.triangle];
    const Eigen::Vector3d w =
        barycentric(hit.point, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
    const double move = 10 * (hit.point - before[i]).norm();
    moves.push_back(move);
    largest.push_back({move, i});
    char line[200];
    std::snprintf(line, sizeof line, "%d %d %d %.6f %.6f %.6f %.3f\n", tri[0], tri[1], tri[2], w[0],
                  w[1], w[2], move);
    out << line;
  }
  std::sort(moves.begin(), moves.end());
  std::sort(largest.rbegin(), largest.rend());
  for (int k = 0; k < 8; ++k)
    std::printf("  point %d moved %.2f mm (%zu observations)\n", largest[k].second,
                largest[k].first, obs[largest[k].second][0].size());
  std::printf("%d of %d views with a face; %d of 468 points re-placed (>= 10 observations)\n",
              found, views, kept);
  std::printf("moved: median %.2f mm, 90th percentile %.2f mm, largest %.2f mm\n", moves[234],
              moves[421], moves.back());
  return out ? 0 : 1;
}
