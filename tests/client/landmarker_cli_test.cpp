// `--landmarker mesh|dlib` on the commands that take it, on the bundled sample photo (a
// render of an ICT head; data/samples/frontal.jpg).
#include <gtest/gtest.h>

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
