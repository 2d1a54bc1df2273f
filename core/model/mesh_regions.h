#pragma once
// Per-vertex region labels on the ICT mesh (paper Fig. 4): eyes, nose, mouth, rest of
// face, unused. Labels are bit flags because regions overlap at their borders: the nose
// overlaps the eyes and the mouth; the eyes and the mouth never touch.
//
// Derivation (reproducible, from the model alone): Dijkstra geodesic distance over the
// skin surface (sub-geometries 0-4, which share their border vertices) from the
// landmark vertices of each feature; a vertex belongs to a region when it is within
// that region's radius. Interior parts follow their region: eye sockets, eyeballs,
// lacrimal/blend/occlusion meshes and eyelashes -> eyes; mouth socket, gums/tongue and
// teeth -> mouth. "Rest of face" is the ICT narrow face area (vertices 0..6705: the face
// without ears, upper forehead and neck). Everything else is unused.
#include <cstdint>
#include <vector>

namespace headcast {

class FaceModel;

enum RegionFlag : uint8_t { kRegionEyes = 1, kRegionNose = 2, kRegionMouth = 4, kRegionRest = 8 };

// The four blend regions in the order the method adds them: rest (the base), then the
// nose, then eyes and mouth (paper section 2.4).
enum class Region { kRest = 0, kNose = 1, kEyes = 2, kMouth = 3 };
constexpr int kNumRegions = 4;
const char* region_name(Region r);
uint8_t region_flag(Region r);

struct RegionRadii {
  // Geodesic radii in cm around each feature's landmark vertices. Defaults: the
  // smallest radii for which the regions cover the whole feature (eye+brow, nostrils,
  // lips) and still overlap where the paper needs it (nose/eyes, nose/mouth);
  // checked by tests/core/model/mesh_regions_test.cpp.
  float eyes = 1.0f;
  float nose = 1.2f;
  float mouth = 1.0f;
};

struct MeshRegions {
  std::vector<uint8_t> labels;  // per vertex, RegionFlag bits; 0 = unused
  // Vertex indices per region (Region order), sorted.
  std::vector<int> vertices[kNumRegions];
  const std::vector<int>& of(Region r) const { return vertices[static_cast<int>(r)]; }
};

MeshRegions compute_mesh_regions(const FaceModel& model, const RegionRadii& radii = {});

}  // namespace headcast
