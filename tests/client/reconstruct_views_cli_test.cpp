// `headcast reconstruct` with side views and videos: textured GLBs that the Khronos
// validator accepts, swapped side views used the right way round (with a warning), side
// views too far from ±30° dropped (with a warning), and the frames a video's tracker picks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "tests/client/cli_runner.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::shell_quoted;

const std::string& kDb = testing::kTestDb;
const std::string kVideo = HEADCAST_TEST_DATA_DIR "/samples/head_turn.avi";

class ReconstructViewsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::make_test_dir("headcast_views_cli");
    // The sample head (identity seed 4242, not in the database) seen at yaw 0, -30, +30.
    const FaceModel model = FaceModel::load(HEADCAST_TEST_DATA_DIR "/ict");
    const auto head = sample_database_heads(model, 1, 4242)[0].vertices;
    for (double yaw : {0.0, -30.0, 30.0}) {
      HeadRenderSetup s;
      s.width = 640;
      s.height = 480;
      s.horizontal_fov_deg = 40;
      s.distance_cm = 55;
      s.rotation.yaw_deg = yaw;
      s.options.background = cv::Vec3b(120, 110, 90);
      cv::imwrite(path("yaw" + std::to_string(int(yaw)) + ".png"),
                  render_head(model, head, s, visible_surface_mask(model)).image);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static CliResult reconstruct(const std::string& args) {
    return testing::run_headcast("reconstruct --db " + shell_quoted(kDb) + " --build-db -o " + shell_quoted(path("out.glb")) +
                                     " " + args,
                                 path("stderr.txt"));
  }
  static nlohmann::json glb_json() { return testing::glb_json(path("out.glb")); }
  static fs::path dir_;
};
fs::path ReconstructViewsCli::dir_;

TEST_F(ReconstructViewsCli, ThreeViewsGiveATexturedGlbThatTheValidatorAccepts) {
  const CliResult r = reconstruct("--frontal " + shell_quoted(path("yaw0.png")) + " --left " +
                                  shell_quoted(path("yaw-30.png")) + " --right " + shell_quoted(path("yaw30.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("left "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right "), std::string::npos) << r.out;
  EXPECT_EQ(glb_json()["images"].size(), 4u);  // face, head, eyes, eyelash strands
  const std::string validate = "node " + shell_quoted(HEADCAST_TEST_SOURCE_DIR "/tools/gltf_validator/validate.js") + " " +
                               shell_quoted(path("out.glb")) + " > " + shell_quoted(path("report.json"));
  EXPECT_EQ(std::system(validate.c_str()), 0) << "gltf-validator found errors (or is missing: run scripts/setup.sh)";
  EXPECT_LT(fs::file_size(path("out.glb")), 10u * 1024 * 1024);
}

TEST_F(ReconstructViewsCli, SwappedSideViewsAreUsedTheRightWayRoundWithAWarning) {
  const CliResult r = reconstruct("--frontal " + shell_quoted(path("yaw0.png")) + " --left " +
                                  shell_quoted(path("yaw30.png")) + " --right " + shell_quoted(path("yaw-30.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("was given as --left"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("using it as --right"), std::string::npos) << r.err;
  // Reported as left = the yaw -30 render.
  EXPECT_NE(r.out.find("left " + path("yaw-30.png")), std::string::npos) << r.out;
}

TEST_F(ReconstructViewsCli, ASideViewFarFromThirtyDegreesIsDroppedWithAWarning) {
  const CliResult r = reconstruct("--frontal " + shell_quoted(path("yaw0.png")) + " --left " +
                                  shell_quoted(path("yaw0.png")) + " --texture-method paper --texture-size 1024");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("too far from"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("left "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(paper)"), std::string::npos) << r.out;
}

TEST_F(ReconstructViewsCli, AVideoGivesTheTrackersFrontalAndSideFrames) {
  const CliResult r = reconstruct("--video " + shell_quoted(kVideo));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frontal " + kVideo + " frame"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left " + kVideo + " frame"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right " + kVideo + " frame"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("video frontal: frame"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(eyes 1.00, mouth 1.00)"), std::string::npos) << r.out;
  EXPECT_EQ(glb_json()["images"].size(), 4u);  // skin, head, eyes and the eyelash strands
}

TEST_F(ReconstructViewsCli, VideoAndPhotosTogetherIsAClearError) {
  const CliResult r = reconstruct("--video " + shell_quoted(kVideo) + " --frontal " + shell_quoted(path("yaw0.png")));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--video cannot be combined"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace headcast
