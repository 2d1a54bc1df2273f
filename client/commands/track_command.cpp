// `headcast track SOURCE [--json-lines] [--frames N] [--landmarks] [--model PATH]`: follows
// the face in a camera or video (capture URI, capture/frame_source.h) frame by frame,
// with the head pose and the frame selector's slot events (frontal, left, right).
//
// --json-lines prints one JSON object per line:
//   {"event":"frame","timestamp_us","sequence","state","found","detected","box":[x,y,w,h],
//    "yaw","pitch","roll","smoothed":{"yaw","pitch","roll"},"fit_quality",["landmarks"]}
//   {"event":"slot","slot":"frontal"|"left"|"right","yaw","score","eyes","mouth","sequence","timestamp_us"}
// Without it, one readable line per frame and per slot event. Stops after N frames, at the
// end of a file source, or never for a live one.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "capture/ffmpeg_log.h"
#include "capture/frame_source.h"
#include "client/command_registry.h"
#include "core/common/error.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/tracking/face_tracker.h"
#include "core/tracking/frame_selector.h"

namespace headcast::cli {
namespace {

struct Options {
  std::string source;
  std::string model_path;
  std::string landmarker = landmarker_name(kDefaultLandmarker);
  bool json_lines = false;
  bool landmarks = false;
  long frames = 0;  // 0: no limit
  double give_up_after_s = 0;  // 0: wait for a live source forever
};

// A live source that delivers nothing for this long is reported (and waited for).
constexpr std::chrono::milliseconds kReadTimeout{2000};

double rounded(double v, int decimals) {
  const double p = std::pow(10.0, decimals);
  return std::round(v * p) / p;
}

nlohmann::ordered_json frame_json(const TrackedFace& t, bool with_landmarks) {
  nlohmann::ordered_json j;
  j["event"] = "frame";
  j["timestamp_us"] = t.timestamp_us;
  j["sequence"] = t.sequence;
  j["state"] = tracking_state_name(t.state);
  j["found"] = t.found;
  j["detected"] = t.detected;
  if (!t.found) return j;
  const cv::Rect2f& b = t.landmarks.box;
  j["box"] = {rounded(b.x, 1), rounded(b.y, 1), rounded(b.width, 1), rounded(b.height, 1)};
  j["yaw"] = rounded(t.pose.yaw_deg, 2);
  j["pitch"] = rounded(t.pose.pitch_deg, 2);
  j["roll"] = rounded(t.pose.roll_deg, 2);
  j["smoothed"] = {{"yaw", rounded(t.smoothed_pose.yaw_deg, 2)},
                   {"pitch", rounded(t.smoothed_pose.pitch_deg, 2)},
                   {"roll", rounded(t.smoothed_pose.roll_deg, 2)}};
  j["fit_quality"] = rounded(t.fit_quality, 3);
  if (with_landmarks) {
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const cv::Point2f& p : t.landmarks.points) pts.push_back({rounded(p.x, 1), rounded(p.y, 1)});
    j["landmarks"] = std::move(pts);
  }
  return j;
}

nlohmann::ordered_json slot_json(const SelectedFrame& s) {
  nlohmann::ordered_json j;
  j["event"] = "slot";
  j["slot"] = slot_name(s.slot);
  j["yaw"] = rounded(s.pose.yaw_deg, 2);
  j["score"] = rounded(s.score, 4);
  j["eyes"] = rounded(s.factors.eyes, 3);    // 1: eyes open
  j["mouth"] = rounded(s.factors.mouth, 3);  // 1: mouth closed
  j["sequence"] = s.sequence;
  j["timestamp_us"] = s.timestamp_us;
  return j;
}

void print_frame_text(const TrackedFace& t) {
  if (!t.found) {
    std::printf("#%-6llu %9.3f s  %-9s no face\n", (unsigned long long)t.sequence,
                t.timestamp_us * 1e-6, tracking_state_name(t.state));
    return;
  }
  const cv::Rect2f& b = t.landmarks.box;
  std::printf("#%-6llu %9.3f s  %-9s box %4.0f,%4.0f %3.0fx%-3.0f  yaw %6.1f  pitch %6.1f  "
              "roll %6.1f  fit %.2f%s\n",
              (unsigned long long)t.sequence, t.timestamp_us * 1e-6, tracking_state_name(t.state),
              b.x, b.y, b.width, b.height, t.pose.yaw_deg, t.pose.pitch_deg, t.pose.roll_deg,
              t.fit_quality, t.detected ? "  (detector ran)" : "");
}

void run(const Options& opt) {
  capture::route_ffmpeg_log([](const std::string& line) {
    std::fprintf(stderr, "headcast: ffmpeg: %s\n", line.c_str());
  });
  const std::unique_ptr<capture::FrameSource> source = capture::open_frame_source(opt.source);
  const FaceModel model = FaceModel::load_default();
  FaceTracker tracker(make_landmark_detector(parse_landmarker(opt.landmarker), opt.model_path),
                      LandmarkModelPoints::from_model(model));
  FrameSelector selector;
  if (!opt.json_lines) std::printf("source: %s\n", source->describe().c_str());

  long done = 0;
  std::string reported_error;
  capture::Frame frame;
  auto last_frame = std::chrono::steady_clock::now();
  while (opt.frames <= 0 || done < opt.frames) {
    if (!source->read(frame, kReadTimeout)) {
      if (source->finished()) break;
      if (opt.give_up_after_s > 0 && std::chrono::steady_clock::now() - last_frame >
                                         std::chrono::duration<double>(opt.give_up_after_s)) {
        const std::string why = source->last_error();
        throw Error("no frame from " + opt.source + " for " +
                    std::to_string(static_cast<int>(opt.give_up_after_s)) + " s (--give-up-after)" +
                    (why.empty() ? "" : ": " + why));
      }
      // A live source that is down is retried by capture; say why once per new reason.
      const std::string why = source->last_error();
      if (!why.empty() && why != reported_error) {
        std::fprintf(stderr, "headcast: waiting for %s: %s\n", opt.source.c_str(), why.c_str());
        reported_error = why;
      }
      continue;
    }
    reported_error.clear();
    last_frame = std::chrono::steady_clock::now();
    const TrackedFace t = tracker.track(frame.bgr, frame.timestamp_us, frame.sequence);
    const std::vector<SelectedFrame> events = selector.offer(frame.bgr, t);
    if (opt.json_lines) {
      std::cout << frame_json(t, opt.landmarks).dump() << '\n';
      for (const SelectedFrame& s : events) std::cout << slot_json(s).dump() << '\n';
      std::cout.flush();  // a consumer reads the stream live
    } else {
      print_frame_text(t);
      for (const SelectedFrame& s : events)
        std::printf("        slot %-7s <- #%llu  yaw %.1f  score %.3f (eyes %.2f, mouth %.2f)\n",
                    slot_name(s.slot), (unsigned long long)s.sequence, s.pose.yaw_deg, s.score,
                    s.factors.eyes, s.factors.mouth);
      std::fflush(stdout);
    }
    ++done;
  }
  if (!opt.json_lines) {
    const TrackerStats& st = tracker.stats();
    std::printf("%ld frames, detector ran on %llu, faces lost %llu\n", done,
                (unsigned long long)st.detections, (unsigned long long)st.lost);
    for (int i = 0; i < kNumSlots; ++i) {
      const auto& b = selector.best(Slot(i));
      if (b)
        std::printf("best %-7s #%llu  yaw %.1f  score %.3f\n", slot_name(Slot(i)),
                    (unsigned long long)b->sequence, b->pose.yaw_deg, b->score);
      else
        std::printf("best %-7s none (no frame within %.0f deg of %.0f)\n", slot_name(Slot(i)),
                    selector.params().tolerance_deg, selector.params().target_yaw_deg[i]);
    }
  }
}

const CommandRegistrar registrar([](CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Follow the face in a camera or video: landmarks, head pose, best frames");
  cmd->add_option("source", opt->source,
                  "Capture URI: v4l2:/dev/video0, http://phone:8080/video, rtsp://..., "
                  "file:clip.avi?realtime=0, images:DIR, or a video path")
      ->required();
  cmd->add_flag("--json-lines", opt->json_lines,
                "One JSON object per line: {\"event\":\"frame\",...} per frame and "
                "{\"event\":\"slot\",\"slot\",\"yaw\",\"score\",\"eyes\",\"mouth\",\"sequence\"} per slot event");
  cmd->add_option("--frames", opt->frames, "Stop after N frames (default: the source's end)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--give-up-after", opt->give_up_after_s,
                  "Exit with an error when the source delivered no frame for this many seconds "
                  "(default: wait for a live camera forever)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--landmarks", opt->landmarks, "Include the 68 landmarks in --json-lines output");
  cmd->add_option("--landmarker", opt->landmarker, landmarker_help())
      ->check(CLI::IsMember(landmarker_names()))
      ->capture_default_str();
  cmd->add_option("--model", opt->model_path,
                  "dlib 68-point shape predictor (default: $HEADCAST_LANDMARK_MODEL or "
                  "/usr/share/dlib/shape_predictor_68_face_landmarks.dat)");
  cmd->footer(
      "A video file plays in real time like a camera; add ?realtime=0 to process every frame "
      "as fast as possible (file:clip.avi?realtime=0). Angles in degrees as in `headcast "
      "landmarks`: yaw > 0 turns the head to the subject's left. Slots: frontal (yaw 0), left "
      "(yaw -30), right (yaw +30); an event means that slot has a new best frame.");
  cmd->callback([opt] { run(*opt); });
});

}  // namespace
}  // namespace headcast::cli
