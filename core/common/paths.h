#pragma once
#include <string>

namespace headcast {

// The data directory (face model, sample media, default database cache location):
// $HEADCAST_DATA_DIR if set, else the directory configured at build time.
std::string data_dir();

// Path of a file under data_dir().
std::string data_path(const std::string& relative);

}  // namespace headcast
