// `headcast db build`: build the head database cache (paper section 2.1) from the
// default sampled ICT heads or from a folder of the user's own heads (OBJ, same topology).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "client/command_registry.h"
#include "client/commands/progress.h"
#include "core/database/database_cache.h"
#include "core/database/head_importer.h"
#include "core/database/head_sampler.h"
#include "core/model/face_model.h"

namespace headcast::cli {
namespace {

struct DbBuildOptions {
  std::string heads_dir;
  int count = 217;
  uint64_t seed = HeadSamplerParams{}.seed;
  std::string output;
};

// HeadDatabase::build takes a plain function: the bar lives here.
Progress& progress_bar() {
  static Progress p;
  return p;
}

void progress(int done, int total) {
  progress_bar().update("rendered " + std::to_string(done) + "/" + std::to_string(total) + " heads",
                        done, total, done == total);
  if (done == total) progress_bar().done();
}

void run_db_build(const DbBuildOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const FaceModel model = FaceModel::load_default();
  std::vector<DatabaseHead> heads = o.heads_dir.empty() ? sample_database_heads(model, o.count, o.seed)
                                                        : import_heads(model, o.heads_dir);
  const HeadDatabase db = HeadDatabase::build(model, std::move(heads), DatabaseParams{}, progress);
  db.save(o.output);
  std::printf("wrote %s: %d heads, %.1f s\n", o.output.c_str(), db.num_heads(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

CommandRegistrar registrar([](CLI::App& app) {
  auto* db = app.add_subcommand("db", "Manage the head database");
  db->require_subcommand(1);
  auto opts = std::make_shared<DbBuildOptions>();
  opts->output = default_database_path();
  auto* build = db->add_subcommand("build", "Render the database heads and build the region models");
  build->add_option("--heads", opts->heads_dir,
                    "Folder of OBJ heads in the ICT topology (26719 vertices, cm) instead of the sampled ones");
  build->add_option("--count", opts->count, "Number of heads sampled from the ICT identity modes")
      ->check(CLI::Range(3, 100000))
      ->capture_default_str();
  build->add_option("--seed", opts->seed, "Seed of the sampled heads")->capture_default_str();
  build
      ->add_option("-o,--output", opts->output,
                   "Cache file to write (the default is where the daemon and "
                   "`reconstruct` look: $HEADCAST_DB or data/cache/heads-217.hcdb)")
      ->capture_default_str();
  build->callback([opts] { run_db_build(*opts); });
});

}  // namespace
}  // namespace headcast::cli
