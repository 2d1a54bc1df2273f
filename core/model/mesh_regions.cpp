#include "core/model/mesh_regions.h"

#include <Eigen/Core>
#include <limits>
#include <queue>

#include "core/model/face_model.h"

namespace headcast {

const char* region_name(Region r) {
  switch (r) {
    case Region::kRest: return "rest";
    case Region::kNose: return "nose";
    case Region::kEyes: return "eyes";
    case Region::kMouth: return "mouth";
  }
  return "?";
}

uint8_t region_flag(Region r) {
  switch (r) {
    case Region::kRest: return kRegionRest;
    case Region::kNose: return kRegionNose;
    case Region::kEyes: return kRegionEyes;
    case Region::kMouth: return kRegionMouth;
  }
  return 0;
}

namespace {

using Adjacency = std::vector<std::vector<std::pair<int, float>>>;

// Edge graph of the skin polygons (geometries 0-4) of the neutral.
Adjacency skin_graph(const FaceModel& m) {
  const auto& x = m.neutral();
  Adjacency adj(m.num_vertices());
  const int last_skin_polygon = m.geometries()[kEyeSocketRight].p_last;
  for (int p = 0; p <= last_skin_polygon; ++p) {
    const int b = m.poly_offsets()[p], e = m.poly_offsets()[p + 1];
    for (int c = b; c < e; ++c) {
      const int v0 = m.poly_vertex()[c], v1 = m.poly_vertex()[c + 1 < e ? c + 1 : b];
      const float len = (Eigen::Vector3f(&x[3 * v0]) - Eigen::Vector3f(&x[3 * v1])).norm();
      adj[v0].emplace_back(v1, len);
      adj[v1].emplace_back(v0, len);
    }
  }
  return adj;
}

// Geodesic distance from a set of seeds, stopping beyond max_dist.
std::vector<float> geodesic(const Adjacency& adj, const std::vector<int>& seeds, float max_dist) {
  std::vector<float> d(adj.size(), std::numeric_limits<float>::infinity());
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  for (int s : seeds) {
    d[s] = 0;
    q.emplace(0.f, s);
  }
  while (!q.empty()) {
    const auto [dist, v] = q.top();
    q.pop();
    if (dist > d[v] || dist > max_dist) continue;
    for (const auto& [w, len] : adj[v]) {
      if (dist + len < d[w]) {
        d[w] = dist + len;
        q.emplace(d[w], w);
      }
    }
  }
  return d;
}

// Seeds for one feature: its landmark vertices plus Face vertices nearest to points
// sampled along the given landmark segments (1-based landmark pairs), so that a region
// is a band around the feature's contours rather than a string of disks.
std::vector<int> contour_seeds(const FaceModel& m, const std::vector<std::pair<int, int>>& segments) {
  const auto& x = m.neutral();
  const auto& lm = m.landmark_vertices();
  const int face_last = m.geometries()[kFace].v_last;
  std::vector<int> seeds;
  for (const auto& [a, b] : segments) {
    const Eigen::Vector3f pa(&x[3 * lm[a - 1]]), pb(&x[3 * lm[b - 1]]);
    seeds.push_back(lm[a - 1]);
    seeds.push_back(lm[b - 1]);
    constexpr int kSamples = 6;
    for (int s = 1; s < kSamples; ++s) {
      const Eigen::Vector3f p = pa + (pb - pa) * (static_cast<float>(s) / kSamples);
      // Snap onto the visible surface: among Face vertices close to p in the frontal
      // (x, y) projection, take the front-most one (a straight segment between two
      // landmarks can pass in front of or behind the surface).
      int best = -1;
      float best_z = -std::numeric_limits<float>::infinity();
      for (int v = 0; v <= face_last; ++v) {
        const float dx = x[3 * v] - p.x(), dy = x[3 * v + 1] - p.y();
        if (dx * dx + dy * dy < 0.3f * 0.3f && x[3 * v + 2] > best_z) best_z = x[3 * v + 2], best = v;
      }
      if (best < 0) continue;
      seeds.push_back(best);
    }
  }
  return seeds;
}

std::vector<std::pair<int, int>> chain(int first, int last, bool closed) {
  std::vector<std::pair<int, int>> out;
  for (int i = first; i < last; ++i) out.emplace_back(i, i + 1);
  if (closed) out.emplace_back(last, first);
  return out;
}

std::vector<std::pair<int, int>> join(std::initializer_list<std::vector<std::pair<int, int>>> parts) {
  std::vector<std::pair<int, int>> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace

MeshRegions compute_mesh_regions(const FaceModel& m, const RegionRadii& radii) {
  const Adjacency adj = skin_graph(m);
  MeshRegions r;
  r.labels.assign(m.num_vertices(), 0);

  auto mark = [&](std::vector<int> seeds, float radius, uint8_t flag) {
    const auto d = geodesic(adj, seeds, radius);
    for (int v = 0; v < m.num_vertices(); ++v)
      if (d[v] <= radius) r.labels[v] |= flag;
  };
  // Eyes: both eye contours and brows, joined brow-to-eye at both ends and across the nose bridge and
  // glabella (Fig. 4 shows one band over both eyes and brows).
  mark(contour_seeds(m, join({chain(18, 22, false), chain(23, 27, false), chain(37, 42, true),
                              chain(43, 48, true), {{18, 37}, {22, 40}, {23, 43}, {27, 46}, {22, 23}, {40, 43}}})),
       radii.eyes, kRegionEyes);
  // Nose: bridge, tip and nostril base.
  mark(contour_seeds(m, join({chain(28, 31, false), chain(32, 36, false), {{31, 32}, {31, 36}}})),
       radii.nose, kRegionNose);
  // Mouth: outer and inner lip contours.
  mark(contour_seeds(m, join({chain(49, 60, true), chain(61, 68, true)})), radii.mouth, kRegionMouth);

  auto mark_geometry = [&](int g, uint8_t flag) {
    for (int v = m.geometries()[g].v_first; v <= m.geometries()[g].v_last; ++v) r.labels[v] |= flag;
  };
  for (int g : {kEyeSocketLeft, kEyeSocketRight, kEyeballLeft, kEyeballRight, kLacrimalLeft,
                kLacrimalRight, kEyeBlendLeft, kEyeBlendRight, kEyeOcclusionLeft,
                kEyeOcclusionRight, kEyelashesLeft, kEyelashesRight})
    mark_geometry(g, kRegionEyes);
  for (int g : {kMouthSocket, kGumsTongue, kTeeth}) mark_geometry(g, kRegionMouth);

  // Rest of face: the ICT narrow face area (vertices 0..6705 of the Face).
  constexpr int kNarrowFaceLast = 6705;
  for (int v = 0; v <= kNarrowFaceLast; ++v) r.labels[v] |= kRegionRest;

  for (int reg = 0; reg < kNumRegions; ++reg) {
    const uint8_t flag = region_flag(static_cast<Region>(reg));
    for (int v = 0; v < m.num_vertices(); ++v)
      if (r.labels[v] & flag) r.vertices[reg].push_back(v);
  }
  return r;
}

}  // namespace headcast
