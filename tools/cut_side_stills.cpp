// Cuts the bundled side-view stills out of the sample video, so the three-photo
// reconstruction (`headcast reconstruct --frontal F --left L --right R`) can be tried
// without a camera: for each side (left: yaw -30, right: yaw +30, the frame selector's
// targets) the frame of data/samples/head_turn.avi whose TRUE yaw (head_turn.json, the
// renderer's exact pose) is nearest the target, with the smallest pitch among near ties.
// Writes left.jpg, right.jpg and side_stills.json (frame index and true pose of each).
//
//   cut_side_stills [SAMPLES_DIR]     (default: data/samples of the build's data dir)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "core/common/paths.h"

namespace {

struct Pick {
  int index = -1;
  double yaw = 0, pitch = 0, roll = 0;
};

// Nearest yaw first; pitch only breaks near ties (0.1 degree of pitch weighs 0.01 of yaw).
Pick nearest(const nlohmann::json& frames, double target_yaw) {
  Pick best;
  double best_cost = 1e9;
  for (const auto& f : frames) {
    const double cost =
        std::abs(f["yaw"].get<double>() - target_yaw) + 0.1 * std::abs(f["pitch"].get<double>());
    if (cost < best_cost) {
      best_cost = cost;
      best = {f["index"].get<int>(), f["yaw"].get<double>(), f["pitch"].get<double>(),
              f["roll"].get<double>()};
    }
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : headcast::data_path("samples");
  std::ifstream in(dir + "/head_turn.json");
  if (!in) {
    std::fprintf(stderr, "cut_side_stills: cannot read %s/head_turn.json\n", dir.c_str());
    return 1;
  }
  const nlohmann::json meta = nlohmann::json::parse(in);
  cv::VideoCapture video(dir + "/" + meta["video"].get<std::string>(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  for (cv::Mat f; video.read(f);) frames.push_back(f.clone());
  if (frames.size() != meta["frames"].size()) {
    std::fprintf(stderr, "cut_side_stills: the video has %zu frames, head_turn.json %zu\n",
                 frames.size(), meta["frames"].size());
    return 1;
  }
  nlohmann::ordered_json out;
  out["generator"] = "tools/cut_side_stills";
  out["source"] = meta["video"];
  out["conventions"] = meta["conventions"];
  for (const auto& [name, target] :
       {std::pair<const char*, double>{"left", -30.0}, {"right", 30.0}}) {
    const Pick p = nearest(meta["frames"], target);
    const std::string file = std::string(name) + ".jpg";
    if (!cv::imwrite(dir + "/" + file, frames[p.index], {cv::IMWRITE_JPEG_QUALITY, 90})) {
      std::fprintf(stderr, "cut_side_stills: cannot write %s/%s\n", dir.c_str(), file.c_str());
      return 1;
    }
    out[name] = {
        {"file", file}, {"frame", p.index}, {"yaw", p.yaw}, {"pitch", p.pitch}, {"roll", p.roll}};
    std::printf("%s: frame %d, true yaw %.2f, pitch %.2f\n", file.c_str(), p.index, p.yaw, p.pitch);
  }
  std::ofstream(dir + "/side_stills.json") << out.dump(1) << "\n";
  return 0;
}
