// `headcast landmarks IMAGE... [--json [--mesh468]] [--landmarker dlib|mesh|hybrid] [--model PATH]`: faces, their 68 landmarks and
// head pose in each image. Exit code 1 when an image cannot be read or shows no face (each
// named on stderr). The text output goes on past a bad image, so one broken file in a batch
// does not hide the results of the others; the JSON is all or nothing: complete (every
// image read, those without a face with "faces":[]) or absent when an image could not be
// read, so a consumer never parses a document that silently lacks an image.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client/command_registry.h"
#include "core/common/error.h"
#include "core/io/image_input.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"

namespace headcast::cli {
namespace {

struct Options {
  std::vector<std::string> images;
  std::string model_path;
  std::string landmarker = landmarker_name(kDefaultLandmarker);
  bool json = false;
  bool mesh468 = false;
};

struct Face {
  FaceLandmarks landmarks;
  HeadPose pose;
};

// Rounded so that the output is readable; landmarks are whole pixels + 0.5 anyway.
double rounded(double v, double unit) { return std::round(v / unit) * unit; }

nlohmann::ordered_json face_json(const Face& f, bool mesh468) {
  nlohmann::ordered_json j;
  const cv::Rect2f& b = f.landmarks.box;
  j["box"] = {b.x, b.y, b.width, b.height};
  nlohmann::ordered_json pts = nlohmann::ordered_json::array();
  for (const cv::Point2f& p : f.landmarks.points) pts.push_back({p.x, p.y});
  j["landmarks"] = std::move(pts);
  j["yaw"] = rounded(f.pose.yaw_deg, 0.01);
  j["pitch"] = rounded(f.pose.pitch_deg, 0.01);
  j["roll"] = rounded(f.pose.roll_deg, 0.01);
  j["confidence"] = rounded(f.landmarks.confidence, 0.001);
  if (mesh468) {
    nlohmann::ordered_json mesh = nlohmann::ordered_json::array();
    for (const cv::Point3f& p : f.landmarks.mesh468)
      mesh.push_back({rounded(p.x, 0.01), rounded(p.y, 0.01), rounded(p.z, 0.01)});
    j["mesh468"] = std::move(mesh);  // empty for the dlib landmarker
  }
  return j;
}

void print_text(const std::string& path, const std::vector<Face>& faces) {
  std::printf("%s: %zu face%s\n", path.c_str(), faces.size(), faces.size() == 1 ? "" : "s");
  for (size_t i = 0; i < faces.size(); ++i) {
    const cv::Rect2f& b = faces[i].landmarks.box;
    const HeadPose& p = faces[i].pose;
    std::printf(
        "  face %zu: box %.0f,%.0f %.0fx%.0f  yaw %.1f  pitch %.1f  roll %.1f deg"
        "  (confidence %.2f, pose fit %.1f px rms)\n",
        i + 1, b.x, b.y, b.width, b.height, p.yaw_deg, p.pitch_deg, p.roll_deg,
        faces[i].landmarks.confidence, p.rms_reprojection_px);
  }
}

void run(const Options& opt) {
  // Loaded once for all images; a missing model is fatal for the whole command.
  const std::unique_ptr<LandmarkDetector> detector =
      make_landmark_detector(parse_landmarker(opt.landmarker), opt.model_path);
  const LandmarkModelPoints model = LandmarkModelPoints::from_model(FaceModel::load_default());

  nlohmann::ordered_json images = nlohmann::ordered_json::array();
  int failed = 0, faceless = 0;
  for (const std::string& path : opt.images) {
    std::vector<Face> faces;
    try {
      const cv::Mat image = read_image_or_throw(path);
      const PoseIntrinsics k = PoseIntrinsics::for_image(image.size());
      // The pose from the 468 points where the landmarker gives them, as the tracker's.
      for (const FaceLandmarks& lm : detector->detect(image))
        faces.push_back({lm, estimate_face_pose(lm, model, k)});
    } catch (const Error& e) {
      std::fprintf(stderr, "headcast: error: %s\n", e.what());
      ++failed;
      continue;
    }
    if (faces.empty()) {
      std::fprintf(stderr, "headcast: error: no face found in %s\n", path.c_str());
      ++faceless;
    }
    if (opt.json) {
      nlohmann::ordered_json entry;
      entry["image"] = path;
      entry["faces"] = nlohmann::ordered_json::array();
      for (const Face& f : faces) entry["faces"].push_back(face_json(f, opt.mesh468));
      images.push_back(std::move(entry));
    } else {
      print_text(path, faces);
    }
  }
  if (opt.json && failed == 0) {
    nlohmann::ordered_json out;
    out["images"] = std::move(images);
    // File names need not be UTF-8; JSON must be, so bad bytes become U+FFFD.
    std::cout << out.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace)
              << std::endl;
  }
  std::fflush(stdout);
  // Each failure was already reported; RuntimeError makes CLI11 exit(1) without more text.
  if (failed > 0 || faceless > 0) throw CLI::RuntimeError(1);
}

const CommandRegistrar registrar([](CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "landmarks", "Find faces, their 68 landmarks (iBUG order) and head pose in images");
  cmd->add_option("images", opt->images, "Image files (JPEG, PNG, ...)")->required();
  cmd->add_flag("--json", opt->json,
                "Print {\"images\":[{\"image\",\"faces\":[{\"box\",\"landmarks\",\"yaw\","
                "\"pitch\",\"roll\",\"confidence\"}]}]} on stdout: every image, or nothing if one "
                "could not be read");
  cmd->add_flag("--mesh468", opt->mesh468,
                "With --json: add \"mesh468\", the mesh landmarker's 468 points [x,y,z] "
                "(z: relative depth in pixels, larger = further away)");
  cmd->add_option("--landmarker", opt->landmarker, landmarker_help())
      ->check(CLI::IsMember(landmarker_names()))
      ->capture_default_str();
  cmd->add_option("--model", opt->model_path,
                  "dlib 68-point shape predictor for --landmarker dlib (default: $HEADCAST_LANDMARK_MODEL or "
                  "/usr/share/dlib/shape_predictor_68_face_landmarks.dat)");
  cmd->footer(
      "Pixels have their origin at the image's top-left corner. Angles in degrees: yaw > 0 "
      "turns the head to the subject's left (nose to image right), pitch > 0 tilts it up, "
      "roll > 0 turns the face counter-clockwise in the image. The default landmark model "
      "(dlib, trained on iBUG 300-W) is not licensed for commercial use; --landmarker mesh "
      "(MediaPipe's models, Apache-2.0) is.");
  cmd->callback([opt] { run(*opt); });
});

}  // namespace
}  // namespace headcast::cli
