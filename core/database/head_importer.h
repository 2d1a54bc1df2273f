#pragma once
// Importing a studio's own scans into the database: a folder of Wavefront OBJ files in
// the model's topology (same vertex count and order, centimetres, as ICT-FaceKit's
// identity OBJs). Only the `v` lines are read; an optional texture beside each OBJ
// (NAME.png or NAME.jpg) is recorded for later texturing.
#include <string>
#include <vector>

#include "core/database/head_database.h"

namespace headcast {

// Reads the vertex positions of one OBJ; throws Error naming the file and line on
// malformed input, or when the vertex count differs from expected_vertices.
std::vector<float> read_obj_vertices(const std::string& path, int expected_vertices);

// All *.obj files of a folder, in name order. Throws Error if there are fewer than 3.
std::vector<DatabaseHead> import_heads(const FaceModel& model, const std::string& dir);

}  // namespace headcast
