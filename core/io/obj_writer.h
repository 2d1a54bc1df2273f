#pragma once
// Writes an ExportMesh as Wavefront OBJ + MTL + texture files, for DCC tools (Blender,
// Maya) that prefer OBJ. Files, all beside obj_path and each written atomically:
//   <stem>.obj          v/vt/vn/f, one usemtl group per primitive
//   <stem>.mtl          one newmtl per primitive (Kd = linear base colour, Pr/Pm, map_Kd)
//   <stem>_tex<i>.jpg   texture i as it is in the mesh (.png for PNG textures)
// Units are METRES, as in the GLB, so both exports of a head line up; the axes are the
// model's (+x subject's left, +y up, +z forward). The OBJ says so in its header.
// Positions are welded per model vertex (a UV seam splits only vt), so tools import one
// connected surface; vt use OBJ's convention (origin bottom-left, v up). OBJ has no morph
// targets and no landmarks: use the GLB for those.
#include <string>

#include "core/io/mesh_export.h"

namespace headcast {

// The texture files are written first and the OBJ last, so an existing OBJ always has its
// MTL and textures. Throws Error if the mesh is inconsistent or a file cannot be written.
void write_obj(const std::string& obj_path, const ExportMesh& mesh);

// The file name (no directory) write_obj uses for texture i of the mesh.
std::string obj_texture_file_name(const std::string& obj_path, const ExportMesh& mesh, int i);

}  // namespace headcast
