#pragma once
// The bundled head-turn video (data/samples/head_turn.avi: an ICT head rendered at yaw
// -40..40) with its exact iBUG points (head_turn.json), and the landmark error measure the
// landmarker tests share.
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "core/model/landmarks2d.h"

namespace headcast::testing {

struct HeadTurnFrame {
  cv::Mat image;
  Landmarks2d truth;
  double yaw = 0;
};

// Every `step`-th frame with its exact landmarks; empty when the sample is missing.
inline std::vector<HeadTurnFrame> head_turn_frames(int step) {
  const std::string data = HEADCAST_TEST_DATA_DIR;
  std::vector<HeadTurnFrame> out;
  std::ifstream f(data + "/samples/head_turn.json");
  if (!f) return out;
  const nlohmann::json meta = nlohmann::json::parse(f);
  cv::VideoCapture video(data + "/samples/head_turn.avi");
  cv::Mat img;
  for (int i = 0; video.read(img); ++i) {
    if (i % step) continue;
    HeadTurnFrame fr;
    fr.image = img.clone();
    fr.yaw = meta["frames"][i]["yaw"];
    for (int k = 0; k < 68; ++k)
      fr.truth[k] = {meta["frames"][i]["landmarks"][k][0], meta["frames"][i]["landmarks"][k][1]};
    out.push_back(fr);
  }
  return out;
}

// Mean point error over points from+1..68 / the outer-eye-corner distance (iBUG 37, 46).
inline double nme(const Landmarks2d& p, const Landmarks2d& truth, int from = 0) {
  double sum = 0;
  for (int i = from; i < 68; ++i) sum += cv::norm(p[i] - truth[i]);
  return sum / (68 - from) / cv::norm(truth[36] - truth[45]);
}

inline double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace headcast::testing
