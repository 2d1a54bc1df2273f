#pragma once
// One exception type for every failure that a user can cause (bad file, bad image,
// missing data). Its message is a complete one-line sentence that names the problem,
// so the CLI and the daemon can print it as is.
#include <stdexcept>
#include <string>

namespace headcast {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace headcast
