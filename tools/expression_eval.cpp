// Live expression measured on the synthetic mouth-open clip (tools/mouth_open_clip.h) of
// several identities, solved as the daemon solves after its first mesh (the shape
// reconstructed from a closed-mouth frontal frame), with and without the neutral
// calibration on that frame (ExpressionSolver::calibrate_neutral). For docs/EVALUATION.md:
//
//   build/expression_eval [--identities 4242,31,32]   (sample_database_heads seeds)
//
// Per identity and both ways: the mean error of the 53 weights per frame against the clip's
// script (jawOpen as rendered, every other weight 0), jawOpen's median and lowest value while
// the mouth is held open, its highest once closed again, and whether issue 12's bound holds
// (held-open median above 0.5, closed again below 0.2). About 3 s per identity.
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "tools/mouth_open_solve.h"
#include "tools/tool_main.h"

namespace {

using namespace headcast;

std::vector<uint64_t> parse_identities(const std::string& list) {
  std::vector<uint64_t> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    try {
      out.push_back(std::stoull(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw Error("--identities: '" + item + "' is not a seed number");
  }
  if (out.empty()) throw Error("--identities: no seeds given");
  return out;
}

void run(int argc, char** argv) {
  std::string identities = "4242,31,32,33,34,35,36,37,38";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--identities" && i + 1 < argc)
      identities = argv[++i];
    else
      throw Error("usage: expression_eval [--identities SEED,SEED,...]");
  }
  const FaceModel model = FaceModel::load_default();
  std::printf("%-8s %-12s %12s %12s %12s %12s  %s\n", "identity", "calibration", "weight err",
              "open median", "open lowest", "closed max", "bound");
  double sum[2][3] = {};
  int held[2] = {}, n = 0;
  for (uint64_t seed : parse_identities(identities)) {
    const std::vector<MouthOpenJpegFrame> frames = render_mouth_open_frames(model, seed);
    for (int cal = 0; cal < 2; ++cal) {
      MouthOpenSolve how;
      how.calibrate = cal == 1;
      const MouthOpenScore s =
          score_mouth_open_clip(model, solve_mouth_open_clip(model, frames, how));
      const bool ok = s.held_open_median > 0.5 && s.closed_again_max < 0.2;
      std::printf("%-8llu %-12s %12.2f %12.2f %12.2f %12.2f  %s\n",
                  static_cast<unsigned long long>(seed), cal ? "frontal" : "none", s.weight_error,
                  s.held_open_median, s.held_open_min, s.closed_again_max, ok ? "holds" : "FAILS");
      sum[cal][0] += s.weight_error, sum[cal][1] += s.held_open_median,
          sum[cal][2] += s.closed_again_max;
      held[cal] += ok;
    }
    ++n;
  }
  for (int cal = 0; cal < 2; ++cal)
    std::printf("%-8s %-12s %12.2f %12.2f %12s %12.2f  holds on %d of %d\n", "mean",
                cal ? "frontal" : "none", sum[cal][0] / n, sum[cal][1] / n, "", sum[cal][2] / n,
                held[cal], n);
}

}  // namespace

int main(int argc, char** argv) {
  return headcast::tool_main("expression_eval", [&] { run(argc, argv); });
}
