// FaceTracker with the mesh landmarker on the bundled head-turn video: it follows the face
// from the landmark network's own ROI and runs BlazeFace only when the face is lost.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/tracking/face_tracker.h"

namespace headcast {
namespace {

const std::string kData = HEADCAST_TEST_DATA_DIR;

struct Video {
  std::vector<cv::Mat> frames;
  std::vector<double> yaw, pitch;
};

Video bundled_video() {
  Video v;
  std::ifstream f(kData + "/samples/head_turn.json");
  if (!f) return v;
  const nlohmann::json meta = nlohmann::json::parse(f);
  cv::VideoCapture video(kData + "/samples/head_turn.avi");
  cv::Mat img;
  for (int i = 0; video.read(img); ++i) {
    v.frames.push_back(img.clone());
    v.yaw.push_back(meta["frames"][i]["yaw"]);
    v.pitch.push_back(meta["frames"][i]["pitch"]);
  }
  return v;
}

FaceTracker mesh_tracker() {
  static const FaceModel model = FaceModel::load_default();
  return FaceTracker(make_landmark_detector(Landmarker::kMesh),
                     LandmarkModelPoints::from_model(model));
}

TEST(MeshTracking, FollowsTheWholeHeadTurnWithOneDetection) {
  const Video v = bundled_video();
  if (v.frames.empty()) GTEST_SKIP() << "no data/samples/head_turn.{avi,json}";
  FaceTracker tracker = mesh_tracker();
  double yaw_error = 0, pitch_error = 0;
  int found = 0;
  for (size_t i = 0; i < v.frames.size(); ++i) {
    const TrackedFace t = tracker.track(v.frames[i], int64_t(i) * 66'667, i);
    if (!t.found) continue;
    ++found;
    yaw_error += std::abs(t.pose.yaw_deg - v.yaw[i]);
    pitch_error += std::abs(t.pose.pitch_deg - v.pitch[i]);
    EXPECT_EQ(t.landmarks.mesh468.size(), 468u);
  }
  EXPECT_EQ(found, int(v.frames.size()));
  EXPECT_EQ(tracker.stats().detections, 1u) << "BlazeFace only for the first frame";
  EXPECT_EQ(tracker.stats().lost, 0u);
  // The raw pose from the 468 points against the neutral (estimate_face_pose), measured
  // 2026-12-24: see the printout. The 68 points against the ICT landmark vertices, as
  // before, gave yaw 2.74 and pitch 6.16 degrees (docs/EVALUATION.md).
  std::printf("mesh tracker pose over %d frames: yaw MAE %.2f, pitch MAE %.2f deg\n", found,
              yaw_error / found, pitch_error / found);
  EXPECT_LT(yaw_error / found, 2.5);
  EXPECT_LT(pitch_error / found, 3.0);
}

TEST(MeshTracking, ALostFaceIsFoundAgainByTheDetector) {
  const Video v = bundled_video();
  if (v.frames.empty()) GTEST_SKIP() << "no data/samples/head_turn.{avi,json}";
  FaceTracker tracker = mesh_tracker();
  const cv::Mat wall(v.frames[0].size(), CV_8UC3, cv::Scalar(90, 110, 120));
  uint64_t seq = 0;
  for (int i = 0; i < 5; ++i, ++seq)
    ASSERT_TRUE(tracker.track(v.frames[i], int64_t(seq) * 66'667, seq).found);
  const TrackedFace gone = tracker.track(wall, int64_t(seq) * 66'667, seq);
  ++seq;
  EXPECT_FALSE(gone.found) << "the network's face presence drops on a bare wall";
  EXPECT_EQ(tracker.stats().lost, 1u);
  const TrackedFace back = tracker.track(v.frames[5], int64_t(seq) * 66'667, seq);
  EXPECT_TRUE(back.found);
  EXPECT_TRUE(back.detected);
}

}  // namespace
}  // namespace headcast
