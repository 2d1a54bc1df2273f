#pragma once
// Writes an ExportMesh as a binary glTF 2.0 file (GLB): one scene, one node "head" with
// one mesh, one primitive and one material per ExportPrimitive, textures embedded.
//
// Layout choices (why):
// * Each primitive gets accessors over its own contiguous vertex range only, so engines
//   that upload per primitive do not copy the whole head once per material.
// * Morph targets are SPARSE accessors of float32 POSITION deltas (core glTF 2.0, no
//   extension needed): the 53 ICT expressions move only part of the head, and dense
//   float32 targets alone would be ~18 MB. Targets carry no normals (smaller file; engines
//   then keep the base normals). The mesh's extras.targetNames names them, weights are 0.
// * The node's extras.headcast.landmarks68 holds the 68 iBUG landmarks, [x, y, z] in
//   metres in the mesh's coordinates, so consumers can anchor things to the face.
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/mesh_export.h"

namespace headcast {

// The GLB bytes. Throws Error if the mesh is inconsistent (check_export_mesh).
std::vector<uint8_t> encode_glb(const ExportMesh& mesh);

// encode_glb, written atomically (a reader never sees a half-written file).
void write_glb(const std::string& path, const ExportMesh& mesh);

}  // namespace headcast
