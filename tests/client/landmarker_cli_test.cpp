// `--landmarker mesh|dlib|hybrid` on the commands that take it, on the bundled sample photo (a
// render of an ICT head; data/samples/frontal.jpg).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/client/cli_runner.h"

namespace {

const std::string kPhoto = std::string(HEADCAST_TEST_DATA_DIR) + "/samples/frontal.jpg";

class LandmarkerCli : public testing::Test {
 protected:
  void SetUp() override { dir_ = headcast::testing::make_test_dir("headcast_landmarker_cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  headcast::testing::CliResult run(const std::string& args) const {
    return headcast::testing::run_headcast(args, (dir_ / "stderr.txt").string());
  }
  std::filesystem::path dir_;
};

TEST_F(LandmarkerCli, MeshGivesTheSampleFaceWith468PointsOnRequest) {
  const auto r = run("landmarks --landmarker mesh --json --mesh468 " +
                     headcast::testing::shell_quoted(kPhoto));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["images"][0]["faces"].size(), 1u);
  const auto& face = j["images"][0]["faces"][0];
  EXPECT_GT(face["confidence"].get<double>(), 0.9);
  ASSERT_EQ(face["mesh468"].size(), 468u);
  EXPECT_EQ(face["mesh468"][0].size(), 3u);
  ASSERT_EQ(face["landmarks"].size(), 68u);
  EXPECT_LT(std::abs(face["yaw"].get<double>()), 10) << "the sample is frontal";
}

// hybrid: the mesh's 468 points and its pose (solved from the 468, so the same as mesh's),
// dlib's 68 points.
TEST_F(LandmarkerCli, HybridHasTheMeshPointsAndPoseAndDlibsSixtyEight) {
  auto face_of = [&](const std::string& landmarker) {
    const auto r = run("landmarks --landmarker " + landmarker + " --json --mesh468 " +
                       headcast::testing::shell_quoted(kPhoto));
    EXPECT_EQ(r.exit_code, 0) << landmarker << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["images"][0]["faces"].size(), 1u) << landmarker;
    return j["images"][0]["faces"][0];
  };
  const auto hybrid = face_of("hybrid"), mesh = face_of("mesh"), dlib = face_of("dlib");
  ASSERT_EQ(hybrid["mesh468"].size(), 468u);
  EXPECT_EQ(hybrid["mesh468"], mesh["mesh468"]);
  for (const char* angle : {"yaw", "pitch", "roll"})
    EXPECT_NEAR(hybrid[angle].get<double>(), mesh[angle].get<double>(), 0.011) << angle;
  ASSERT_EQ(hybrid["landmarks"].size(), 68u);
  double to_dlib = 0, to_mesh = 0;
  for (int i = 0; i < 68; ++i)
    for (int c = 0; c < 2; ++c) {
      const double h = hybrid["landmarks"][i][c].get<double>();
      to_dlib += std::abs(h - dlib["landmarks"][i][c].get<double>());
      to_mesh += std::abs(h - mesh["landmarks"][i][c].get<double>());
    }
  EXPECT_LT(to_dlib, 0.5 * to_mesh) << "the 68 points are dlib's predictor's";
}

TEST_F(LandmarkerCli, Mesh468OnlyOnRequest) {
  const auto r =
      run("landmarks --landmarker mesh --json " + headcast::testing::shell_quoted(kPhoto));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["images"][0]["faces"][0].contains("mesh468"));
}

TEST_F(LandmarkerCli, AnUnknownLandmarkerIsRejectedByName) {
  for (const char* cmd : {"landmarks", "track"}) {
    const auto r =
        run(std::string(cmd) + " --landmarker hog " + headcast::testing::shell_quoted(kPhoto));
    EXPECT_NE(r.exit_code, 0) << cmd;
    EXPECT_NE(r.err.find("hog"), std::string::npos) << cmd << ": " << r.err;
  }
}

}  // namespace
