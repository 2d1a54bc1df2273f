#pragma once
// The mesh that the file writers (glb_writer, obj_writer) export: the ICT head turned into
// GPU-style vertices (one per UV index), in metres, with glTF UVs, smooth normals, one
// primitive per material, the 53 expression shapes as morph targets and the 68 landmarks.
//
// Axes stay the model's: +x subject's left, +y up, +z forward, which are glTF's axes too
// (a glTF asset faces +z). Only the unit changes: glTF is in metres, the model in cm.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/eyelash_texture.h"
#include "core/model/face_model.h"

namespace headcast {

struct ExportOptions {
  bool include_morph_targets = true;
  // Sub-geometry ids (GeometryId) to keep; empty = default_export_parts().
  std::vector<int> parts;
  // An expression delta whose largest component (in metres) is below this is stored as
  // exactly zero. Sparse morph targets store only non-zero deltas, and about a third of the
  // ICT's non-zero deltas are below 10 µm (invisible; a 2048 texel on the face is ~120 µm).
  // Dropping them keeps the default GLB under 10 MB without quantising the rest. 0 = keep all.
  float morph_zero_below_m = 1e-5f;
};

struct ExportTexture {
  std::string mime;            // "image/jpeg" or "image/png"
  std::vector<uint8_t> bytes;  // the encoded file, as it is embedded or written
};

// glTF material alphaMode: OPAQUE ignores alpha; MASK draws texels with alpha >=
// alpha_cutoff fully and the rest not at all (no sorting needed: strands, cut-outs);
// BLEND mixes by alpha (thin transparent films; engines must depth-sort these).
enum class AlphaMode { kOpaque, kMask, kBlend };

struct ExportPrimitive {
  std::string material;           // material name, also the OBJ usemtl name
  std::vector<uint32_t> indices;  // triangles, indices into the export vertices
  int texture = -1;               // index into ExportMesh::textures, or -1
  // Linear RGBA (glTF baseColorFactor). Alpha < 1 makes the writers emit a blended
  // material unless alpha_mode says MASK.
  float base_color[4] = {1, 1, 1, 1};
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;  // MASK only
  float roughness = 0.6f;
  bool double_sided = false;      // for open, thin parts seen from both sides (eyelashes)
};

struct ExportMorphTarget {
  std::string name;                   // ARKit-style name, e.g. "jawOpen"
  std::vector<float> position_deltas; // 3 floats per export vertex, metres
};

struct ExportMesh {
  // Per export vertex: 3, 3 and 2 floats. Metres; unit normals; glTF UVs (origin top-left,
  // v down, inside the vertex's own texture tile).
  std::vector<float> positions, normals, uvs;
  std::vector<ExportPrimitive> primitives;
  std::vector<ExportMorphTarget> morph_targets;
  std::vector<ExportTexture> textures;
  std::vector<std::array<float, 3>> landmarks68;  // metres, mesh coordinates, iBUG order
  std::vector<int> export_to_model_vertex;         // model vertex of each export vertex
  std::vector<int> export_to_model_uv;             // model uv index of each export vertex

  int num_vertices() const { return static_cast<int>(positions.size() / 3); }
};

// The parts a VR avatar needs: the skin (face, head/neck, mouth and eye sockets), gums and
// tongue, teeth, eyeballs and eyelashes. Lacrimal fluid, eye blend and eye occlusion are
// dropped: they are thin see-through layers over the eyes that only look right with
// blended, depth-sorted shaders; drawn opaque (the default in most engines) they hide the
// eyes behind grey films.
std::vector<int> default_export_parts();

// glTF texture coordinates of a model UV: the position inside the UV's own tile
// (u - floor(u)), with v flipped because glTF's origin is the image's top-left corner.
std::array<float, 2> gltf_uv(float u, float v);

// Builds the export mesh from a shape of the model (V*3 floats, cm; e.g. FaceModel::shape()).
// Throws Error if vertices_cm has the wrong size or non-finite values, or a part id is bad.
ExportMesh build_export_mesh(const FaceModel& model, const std::vector<float>& vertices_cm,
                             const ExportOptions& options = {});

// Adds a texture and makes it the base colour map of the primitive(s) with that material
// (their base colour becomes white so the texture is not tinted). Returns its index.
// Throws Error if no primitive has that material or the bytes are not a JPEG/PNG of that mime.
int attach_texture(ExportMesh& mesh, const std::string& material, ExportTexture texture);

// Gives the "eyelashes" primitive the strand texture (eyelash_texture.h, PNG with alpha)
// and an alphaMode MASK material, so that engines draw strands and the lid between
// them, not the cards' opaque dark bands. The texture is made once per process and
// recipe (~20 ms), not per head. Returns its texture index, or -1 if the mesh has no
// eyelashes (they were not among the exported parts).
int attach_eyelash_strands(ExportMesh& mesh, const FaceModel& model, const EyelashRecipe& recipe = {});

// Throws Error naming the first inconsistency (array sizes, indices out of range,
// non-finite values, bad texture references) so that writers never emit a broken file.
void check_export_mesh(const ExportMesh& mesh);

}  // namespace headcast
