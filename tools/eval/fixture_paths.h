#pragma once
// Where the evaluation's committed fixtures live (tests/data/, e.g. tests/data/sfm for the
// Surrey Face Model): $HEADCAST_EVAL_FIXTURES if set, else the checkout's tests/data.
#include <string>

namespace headcast::eval {

std::string fixture_dir();
std::string fixture_path(const std::string& relative);

}  // namespace headcast::eval
