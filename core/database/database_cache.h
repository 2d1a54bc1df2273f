#pragma once
// Where the CLI and the daemon find the head database, and building it on first use.
#include <string>

#include "core/database/head_database.h"

namespace headcast {

// $HEADCAST_DB if set, else <data dir>/cache/heads-217.hcdb.
std::string default_database_path();

// Loads the cache at `path`; when the file does not exist, builds the default database
// (217 sampled heads), saves it there and returns it. A corrupt or mismatched cache is an
// Error (it is never silently replaced: the user may have built it from their own heads).
HeadDatabase load_or_build_database(const FaceModel& model, const std::string& path, bool verbose);

// The rule of the daemon's and the CLI's --db: a path given by the user that does not exist
// is a typo until --build-db says otherwise. Throws Error ("--db 'PATH' does not exist (build
// it with `headcast db build -o PATH`, or add --build-db to build it now)") when `path` is
// set, missing and `build_db` is false; an empty path (the default cache) always passes.
void check_database_path(const std::string& path, bool build_db);

}  // namespace headcast
