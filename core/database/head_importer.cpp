#include "core/database/head_importer.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/model/face_model.h"

namespace headcast {

std::vector<float> read_obj_vertices(const std::string& path, int expected) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open head OBJ '" + path + "'");
  std::vector<float> v;
  v.reserve(static_cast<size_t>(expected) * 3);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.size() < 2 || line[0] != 'v' || line[1] != ' ') continue;
    std::istringstream s(line.substr(2));
    float x, y, z;
    if (!(s >> x >> y >> z)) throw Error("'" + path + "' line " + std::to_string(line_no) + ": malformed vertex");
    v.insert(v.end(), {x, y, z});
  }
  if (static_cast<int>(v.size() / 3) != expected)
    throw Error("'" + path + "' has " + std::to_string(v.size() / 3) + " vertices; heads must have the model's " +
                std::to_string(expected) + " (same topology and order)");
  return v;
}

std::vector<DatabaseHead> import_heads(const FaceModel& model, const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw Error("head folder '" + dir + "' does not exist");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".obj") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.size() < 3)
    throw Error("head folder '" + dir + "' has " + std::to_string(files.size()) + " OBJ files; at least 3 are needed");
  std::vector<DatabaseHead> heads;
  for (const auto& f : files) heads.push_back({f.stem().string(), read_obj_vertices(f.string(), model.num_vertices())});
  return heads;
}

}  // namespace headcast
