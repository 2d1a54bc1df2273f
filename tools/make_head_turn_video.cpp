// Renders the synthetic head-turn test subject (tools/eval/synthetic_head_turn.h) as a
// video with a JSON sidecar holding the exact pose, time and 68 landmark projections of
// every frame. The bundled data/samples/head_turn.avi is its default output:
//
//   make_head_turn_video data/samples/head_turn.avi
//
// Options: --fps N (15), --width W --height H (640x480), --seconds-hold S (1),
// --seconds-sweep S (9), --max-yaw DEG (40), --pitch-wobble DEG (5), --seed N (4242),
// --distance CM (50), --quality Q (JPEG quality of .avi, 80).
//
// Container: .avi is Motion-JPEG written by OpenCV's own AVI muxer (no FFmpeg encoder
// needed, and every frame is a JPEG, as from a webcam); .mp4 is MPEG-4 part 2 (mp4v) via
// FFmpeg. Both read back with OpenCV 4.6's FFmpeg backend. The head is an ICT identity
// rendered grey (Lambert, the paper's five lights) with procedural irises on its eyeballs,
// on a coloured wall: made
// only from the MIT-licensed ICT model, so the project can ship it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "tools/eval/synthetic_head_turn.h"

namespace {

using headcast::Error;

struct Options {
  std::string output;
  headcast::HeadTurnScript script;
  headcast::SubjectSetup subject;
  int quality = 80;
};

double number(const char* flag, const char* value) {
  char* end = nullptr;
  const double v = std::strtod(value, &end);
  if (end == value || *end != '\0' || !std::isfinite(v))
    throw Error(std::string(flag) + " needs a number, got '" + value + "'");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) != 0) {
      if (!o.output.empty()) throw Error("more than one output file given");
      o.output = a;
      continue;
    }
    if (i + 1 >= argc) throw Error(a + " needs a value");
    const double v = number(a.c_str(), argv[++i]);
    if (a == "--fps") o.script.fps = v;
    else if (a == "--width") o.subject.width = int(v);
    else if (a == "--height") o.subject.height = int(v);
    else if (a == "--seconds-hold") o.script.hold_s = v;
    else if (a == "--seconds-sweep") o.script.sweep_s = v;
    else if (a == "--max-yaw") o.script.max_yaw_deg = v;
    else if (a == "--pitch-wobble") o.script.pitch_wobble_deg = v;
    else if (a == "--seed") o.subject.identity_seed = uint64_t(v);
    else if (a == "--distance") o.subject.distance_cm = v;
    else if (a == "--quality") o.quality = int(v);
    else throw Error("unknown option " + a);
  }
  if (o.output.empty()) throw Error("no output file given (e.g. head_turn.avi)");
  if (!(o.script.fps > 0 && o.script.fps <= 120)) throw Error("--fps must be in (0, 120]");
  if (o.quality < 1 || o.quality > 100) throw Error("--quality must be 1..100");
  return o;
}

std::string sidecar_path(const std::string& video) {
  const size_t dot = video.find_last_of('.');
  const size_t slash = video.find_last_of('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? video.substr(0, dot) : video) + ".json";
}

// v to `decimals` places; dividing by an exact power of ten gives the double nearest to
// the decimal, which the JSON writer prints short ("238.64", not "238.64000000000001").
double rounded(double v, int decimals) {
  const double p = std::pow(10.0, decimals);
  return std::round(v * p) / p;
}

void run(const Options& o) {
  const std::string ext = o.output.size() >= 4 ? o.output.substr(o.output.size() - 4) : "";
  const bool avi = ext == ".avi";
  if (!avi && ext != ".mp4") throw Error("output must end in .avi (MJPEG) or .mp4 (mp4v)");

  const headcast::FaceModel model = headcast::FaceModel::load_default();
  const headcast::SyntheticSubject subject(model, o.subject);
  const cv::Size size(o.subject.width, o.subject.height);
  cv::VideoWriter writer;
  if (avi) {
    writer.open(o.output, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                o.script.fps, size);
    if (writer.isOpened()) writer.set(cv::VIDEOWRITER_PROP_QUALITY, o.quality);
  } else {
    writer.open(o.output, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), o.script.fps,
                size);
  }
  if (!writer.isOpened()) throw Error("cannot write video " + o.output);

  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const headcast::HeadTurnFrame& f : headcast::head_turn_frames(o.script)) {
    const headcast::HeadRender r = subject.render(f.rotation);
    writer.write(r.image);
    nlohmann::ordered_json j;
    j["index"] = f.index;
    j["timestamp_us"] = f.timestamp_us;
    j["yaw"] = rounded(f.rotation.yaw_deg, 4);
    j["pitch"] = rounded(f.rotation.pitch_deg, 4);
    j["roll"] = rounded(f.rotation.roll_deg, 4);
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const cv::Point2f& p : r.landmarks) pts.push_back({rounded(p.x, 2), rounded(p.y, 2)});
    j["landmarks"] = std::move(pts);
    frames.push_back(std::move(j));
  }
  writer.release();

  nlohmann::ordered_json side;
  side["generator"] = "tools/make_head_turn_video";
  side["video"] = o.output.substr(o.output.find_last_of('/') + 1);
  side["width"] = size.width;
  side["height"] = size.height;
  side["fps"] = o.script.fps;
  side["focal_px"] = subject.focal_px();
  side["conventions"] =
      "degrees, core/render/camera.h: yaw > 0 turns the head to the subject's left (nose to "
      "image right), pitch > 0 up, roll > 0 counter-clockwise in the image; landmarks: iBUG "
      "68 order, exact projections, pixels from the image's top-left corner";
  side["script"] = {{"hold_s", o.script.hold_s},
                    {"sweep_s", o.script.sweep_s},
                    {"max_yaw_deg", o.script.max_yaw_deg},
                    {"pitch_wobble_deg", o.script.pitch_wobble_deg},
                    {"pitch_period_s", o.script.pitch_period_s}};
  side["subject"] = {{"identity_seed", o.subject.identity_seed},
                     {"distance_cm", o.subject.distance_cm},
                     {"background_bgr",
                      {o.subject.background[0], o.subject.background[1], o.subject.background[2]}}};
  // One frame per line: small enough to diff, easy to grep.
  side["frames"] = nlohmann::ordered_json::array();
  std::string text = side.dump(1);
  const std::string empty_frames = "\"frames\": []";
  std::string lines = "\"frames\": [\n";
  for (size_t i = 0; i < frames.size(); ++i)
    lines += "  " + frames[i].dump() + (i + 1 < frames.size() ? ",\n" : "\n");
  text.replace(text.find(empty_frames), empty_frames.size(), lines + " ]");
  const std::string json_path = sidecar_path(o.output);
  std::ofstream out(json_path);
  out << text << '\n';
  if (!out) throw Error("cannot write " + json_path);
  std::printf("%s: %d frames %dx%d @ %g fps; poses in %s\n", o.output.c_str(),
              o.script.num_frames(), size.width, size.height, o.script.fps, json_path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  try {
    run(parse(argc, argv));
  } catch (const Error& e) {
    std::fprintf(stderr, "make_head_turn_video: %s\n", e.what());
    return 1;
  }
  return 0;
}
