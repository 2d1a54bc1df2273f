#include "core/database/database_cache.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/paths.h"
#include "core/database/head_sampler.h"

namespace headcast {

std::string default_database_path() {
  const char* env = std::getenv("HEADCAST_DB");
  if (env != nullptr && *env != '\0') return env;
  return data_path("cache/heads-217.hcdb");
}

HeadDatabase load_or_build_database(const FaceModel& model, const std::string& path, bool verbose) {
  namespace fs = std::filesystem;
  if (fs::exists(path)) return HeadDatabase::load(path, model);
  if (verbose) std::fprintf(stderr, "headcast: no head database at '%s'; building the default one (217 heads)...\n", path.c_str());
  HeadDatabase db = HeadDatabase::build(model, sample_database_heads(model, 217, HeadSamplerParams{}.seed));
  std::error_code ec;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  try {
    db.save(path);
    if (verbose) std::fprintf(stderr, "headcast: saved the head database to '%s'\n", path.c_str());
  } catch (const Error& e) {
    // Still usable for this run; say why it could not be kept.
    std::fprintf(stderr, "headcast: warning: %s (the database will be rebuilt next time)\n", e.what());
  }
  return db;
}

void check_database_path(const std::string& path, bool build_db) {
  if (!path.empty() && !build_db && !std::filesystem::exists(path))
    throw Error("--db '" + path + "' does not exist (build it with `headcast db build -o " + path +
                "`, or add --build-db to build it now)");
}

}  // namespace headcast
