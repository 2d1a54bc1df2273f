// Writes the input images of the MediaPipe parity fixture (tests/data/mediapipe/): face
// crops at the landmark network's 192x192 and whole frames at BlazeFace's 128x128, from the
// bundled sample photo and three frames of the bundled head-turn video (frontal, about -40
// and +39 degrees of yaw). tools/mediapipe/make_parity_fixture.sh then runs the original
// .tflite graphs on them with tools/mediapipe/tflite_numpy.py.
//
// The crop is a square around the 68 landmarks (the video's exact ones from
// head_turn.json, dlib's on the photo), 1.7 times their larger extent and centred a little
// above their centre, close to the region MediaPipe feeds the network. The 128x128 input is
// the whole frame padded to a square with black, as MediaPipe letterboxes it.
//
// Usage: make_parity_inputs OUT_DIR
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/paths.h"
#include "core/landmarks/landmark_detector.h"

namespace {

cv::Mat crop_192(const cv::Mat& bgr, const std::vector<cv::Point2f>& points) {
  const cv::Rect2f r = cv::boundingRect(points);
  const float side = 1.7f * std::max(r.width, r.height);
  const cv::Point2f centre(r.x + r.width / 2, r.y + r.height / 2 - 0.05f * side);
  // Affine map of the square onto 192x192 (pixels outside the image are black).
  const float s = 192.0f / side;
  cv::Mat m = (cv::Mat_<double>(2, 3) << s, 0, 96 - s * centre.x, 0, s, 96 - s * centre.y);
  cv::Mat out;
  cv::warpAffine(bgr, out, m, cv::Size(192, 192), cv::INTER_AREA, cv::BORDER_CONSTANT);
  return out;
}

cv::Mat letterbox_128(const cv::Mat& bgr) {
  const int side = std::max(bgr.cols, bgr.rows);
  cv::Mat square(side, side, CV_8UC3, cv::Scalar::all(0));
  bgr.copyTo(square(cv::Rect((side - bgr.cols) / 2, (side - bgr.rows) / 2, bgr.cols, bgr.rows)));
  cv::Mat out;
  cv::resize(square, out, cv::Size(128, 128), 0, 0, cv::INTER_AREA);
  return out;
}

void write(const std::string& dir, const std::string& name, const cv::Mat& bgr,
           const std::vector<cv::Point2f>& points) {
  cv::imwrite(dir + "/" + name + "_192.png", crop_192(bgr, points));
  cv::imwrite(dir + "/" + name + "_128.png", letterbox_128(bgr));
  std::printf("%s\n", name.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_parity_inputs OUT_DIR\n");
    return 2;
  }
  const std::string out = argv[1];
  try {
    const cv::Mat photo = cv::imread(headcast::data_path("samples/frontal.jpg"));
    auto detector = headcast::make_dlib_landmark_detector();
    const auto faces = detector->detect(photo);
    if (faces.empty()) throw std::runtime_error("no face in samples/frontal.jpg");
    write(out, "photo_frontal", photo, {faces[0].points.begin(), faces[0].points.end()});

    std::ifstream f(headcast::data_path("samples/head_turn.json"));
    const nlohmann::json meta = nlohmann::json::parse(f);
    cv::VideoCapture video(headcast::data_path("samples/head_turn.avi"));
    const std::vector<std::pair<int, std::string>> frames = {
        {5, "turn_frontal"}, {50, "turn_right"}, {120, "turn_left"}};
    cv::Mat frame;
    for (int i = 0, k = 0; k < static_cast<int>(frames.size()) && video.read(frame); ++i) {
      if (i != frames[k].first) continue;
      std::vector<cv::Point2f> points;
      for (const auto& p : meta["frames"][i]["landmarks"]) points.emplace_back(p[0], p[1]);
      write(out, frames[k].second, frame, points);
      ++k;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_parity_inputs: %s\n", e.what());
    return 1;
  }
  return 0;
}
