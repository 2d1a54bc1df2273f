// Writes the synthetic mouth-open clip (tools/mouth_open_clip.h) as a Motion-JPEG AVI with a
// JSON sidecar (same name, .json) holding each frame's time and true jawOpen weight, and
// the script's held-open and closed-again intervals. For the browser test of issue 12
// (jawOpen in the page above 0.5 while open, below 0.2 after) and anyone checking live
// expression by hand:
//
//   build/make_mouth_open_video out/mouth_open.avi [--loops N] [--quality Q]
//   build/service/headcastd --source 'file:out/mouth_open.avi?loop=1'
//
// --loops repeats the clip N times in the file (default 1); --quality is the JPEG quality
// (default 85).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "tools/mouth_open_clip.h"
#include "tools/tool_main.h"

namespace {

using headcast::Error;

void run(int argc, char** argv) {
  std::string output;
  int loops = 1, quality = 85;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--loops" || a == "--quality") {
      if (i + 1 >= argc) throw Error(a + " needs a value");
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || v < 1 || v > 100) throw Error(a + " needs a whole number 1..100");
      (a == "--loops" ? loops : quality) = static_cast<int>(v);
    } else if (a.rfind("--", 0) == 0) {
      throw Error("unknown option " + a);
    } else if (!output.empty()) {
      throw Error("more than one output file given");
    } else {
      output = a;
    }
  }
  if (output.size() < 5 || output.substr(output.size() - 4) != ".avi")
    throw Error("give an output file ending in .avi (Motion-JPEG)");
  const headcast::FaceModel model = headcast::FaceModel::load_default();
  const headcast::MouthOpenClip clip(model);
  const headcast::MouthOpenScript& s = clip.script();
  cv::VideoWriter writer(output, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), s.fps,
                         cv::Size(640, 480));
  if (!writer.isOpened()) throw Error("cannot write video " + output);
  writer.set(cv::VIDEOWRITER_PROP_QUALITY, quality);
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (int loop = 0; loop < loops; ++loop)
    for (int i = 0; i < clip.num_frames(); ++i) {
      const headcast::MouthOpenFrame f = clip.frame(i);
      writer.write(f.image);
      const int n = loop * clip.num_frames() + i;
      frames.push_back({{"index", n},
                        {"timestamp_us", static_cast<int64_t>(n * 1e6 / s.fps + 0.5)},
                        {"jawOpen", std::round(f.jaw_open * 1e4) / 1e4}});
    }
  writer.release();
  const double clip_s = clip.num_frames() / s.fps;
  nlohmann::ordered_json side;
  side["generator"] = "tools/make_mouth_open_video";
  side["fps"] = s.fps;
  side["focal_px"] = clip.focal_px();
  side["clip_s"] = clip_s;
  side["loops"] = loops;
  side["open_weight"] = s.open_weight;
  // Seconds from each loop's start: where jawOpen must be > 0.5, and where < 0.2 (the
  // closed end, after 0.3 s for tracking and smoothing to settle).
  side["held_open_s"] = {s.closed_s + s.ramp_s, s.closed_s + s.ramp_s + s.open_s};
  side["closed_again_s"] = {s.closed_s + 2 * s.ramp_s + s.open_s + 0.3, clip_s};
  side["frames"] = std::move(frames);
  const std::string json = output.substr(0, output.size() - 4) + ".json";
  std::ofstream(json) << side.dump(1) << "\n";
  std::printf("wrote %s (%d frames) and %s\n", output.c_str(), loops * clip.num_frames(), json.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  return headcast::tool_main("make_mouth_open_video", [&] { run(argc, argv); });
}
