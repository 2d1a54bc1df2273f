// The converted MediaPipe networks (data/mediapipe/*.onnx, run by OpenCV DNN) against the
// original .tflite graphs executed independently by tools/mediapipe/tflite_numpy.py on
// the same inputs (fixture: tests/data/mediapipe/, made by
// tools/mediapipe/make_parity_fixture.sh).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/landmarks/blazeface.h"
#include "core/landmarks/face_mesh.h"

namespace headcast {
namespace {

const std::string kFixture = std::string(HEADCAST_TEST_SOURCE_DIR) + "/tests/data/mediapipe/";
const char* const kImages[] = {"photo_frontal", "turn_frontal", "turn_left", "turn_right"};

std::vector<std::vector<double>> read_rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::vector<double> row;
    for (double v; s >> v;) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

bool have_fixture() { return std::filesystem::exists(kFixture + "turn_frontal_192.png"); }

TEST(MediaPipeParity, LandmarkNetworkMatchesTheTfliteGraphWithinHalfAPixel) {
  if (!have_fixture()) GTEST_SKIP() << "no parity fixture in " << kFixture;
  FaceMeshNetwork net;
  for (const char* name : kImages) {
    SCOPED_TRACE(name);
    const cv::Mat crop = cv::imread(kFixture + name + "_192.png", cv::IMREAD_COLOR);
    const auto expected = read_rows(kFixture + name + "_landmarks.txt");
    ASSERT_FALSE(crop.empty());
    ASSERT_EQ(expected.size(), 469u);
    cv::Mat points;
    float logit = 0;
    net.run_crop(crop, points, logit);
    ASSERT_EQ(points.total(), 1404u);
    double worst_xy = 0, worst_z = 0;
    for (int i = 0; i < 468; ++i) {
      const float* p = points.ptr<float>() + 3 * i;
      worst_xy = std::max(worst_xy, std::hypot(p[0] - expected[i][0], p[1] - expected[i][1]));
      worst_z = std::max(worst_z, std::abs(p[2] - expected[i][2]));
    }
    EXPECT_LE(worst_xy, 0.5) << "largest 2D difference over the 468 points, input pixels";
    EXPECT_LE(worst_z, 0.5);
    EXPECT_NEAR(logit, expected[468][0], 0.01);
    // The fixture is a face: the reference itself says so.
    EXPECT_GT(expected[468][0], 5);
  }
}

TEST(MediaPipeParity, BlazeFaceMatchesTheTfliteGraph) {
  if (!have_fixture()) GTEST_SKIP() << "no parity fixture in " << kFixture;
  BlazeFace net;
  for (const char* name : kImages) {
    SCOPED_TRACE(name);
    const cv::Mat input = cv::imread(kFixture + name + "_128.png", cv::IMREAD_COLOR);
    const auto rows = read_rows(kFixture + name + "_blazeface.txt");
    ASSERT_FALSE(input.empty());
    ASSERT_EQ(rows.size(), 896u + 1 + 8);
    cv::Mat reg, logits;
    net.run(input, reg, logits);
    double worst_logit = 0, worst_reg = 0;
    for (int k = 0; k < 896; ++k)
      worst_logit = std::max(worst_logit, std::abs(logits.at<float>(k) - rows[k][1]));
    for (int r = 897; r < 897 + 8; ++r) {
      const int k = int(rows[r][0]);
      for (int j = 0; j < 16; ++j)
        worst_reg = std::max(worst_reg, double(std::abs(reg.at<float>(k, j) - rows[r][1 + j])));
    }
    EXPECT_LE(worst_logit, 0.01);
    EXPECT_LE(worst_reg, 0.05) << "input pixels of the 128x128 image";
  }
}

}  // namespace
}  // namespace headcast
