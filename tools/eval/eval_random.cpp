#include "tools/eval/eval_random.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace headcast::eval {

double EvalRandom::uniform() {
  return (static_cast<double>(rng_() >> 11) + 1.0) / 9007199254740992.0;
}

int EvalRandom::below(int n) {
  if (n <= 0) throw Error("eval random: below(n) needs n > 0");
  return std::min(n - 1, static_cast<int>(uniform() * n));
}

double EvalRandom::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(uniform()));
  const double theta = 2.0 * M_PI * uniform();
  spare_ = r * std::sin(theta);
  has_spare_ = true;
  return r * std::cos(theta);
}

double EvalRandom::truncated_normal(double limit) {
  if (!(limit > 0.5)) throw Error("eval random: the truncation limit must be above 0.5 sd");
  for (;;) {
    const double z = normal();
    if (std::abs(z) <= limit) return z;
  }
}

}  // namespace headcast::eval
