// `headcast reconstruct` with a side view of another person: it is recognised by its
// colours and pattern (core/texture/view_consistency.h), left out with a warning that
// names the file and the score, and the head is still written from the usable views.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/model/face_model.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "core/texture/texture_evaluation.h"
#include "tests/client/cli_runner.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::shell_quoted;

const std::string& kDb = testing::kTestDb;

class ReconstructOtherPersonCli : public ::testing::Test {
 protected:
  // Person A (identity 4242, freckled light skin) at yaw 0, +30 and -30 (under a side
  // light, 20% darker), and person B (identity 101, darker skin) at yaw -30.
  static void SetUpTestSuite() {
    dir_ = testing::make_test_dir("headcast_other_person_cli");
    const FaceModel model = FaceModel::load(HEADCAST_TEST_DATA_DIR "/ict");
    const FaceUvLayout layout = face_uv_layout(model, 1024);
    SkinRecipe a;
    a.base = cv::Vec3b(105, 135, 185);
    a.cheeks = cv::Vec3b(100, 110, 200);
    a.freckles = 3000;
    a.seed = 77;
    SkinRecipe b;
    b.base = cv::Vec3b(60, 85, 125);
    b.lips = cv::Vec3b(70, 70, 120);
    b.seed = 9;
    const auto shoot = [&](uint64_t identity, const SkinRecipe& recipe, double yaw, float exposure,
                           const std::vector<DirectionalLight>& lights, const std::string& name) {
      const std::vector<float> head = sample_database_heads(model, 1, identity)[0].vertices;
      const Camera cam =
          Camera::looking_at_head(640, 480, 40, 55, face_centre(model, head), {yaw, 0, 0});
      RenderOptions o;
      o.background = cv::Vec3b(120, 110, 90);
      o.lights = lights;
      cv::Mat image = render_textured_head(model, head, make_skin_texture(layout, recipe), cam, o);
      image.convertTo(image, CV_8UC3, exposure);
      cv::imwrite(path(name), image);
    };
    const std::vector<DirectionalLight> side_light{
        {Eigen::Vector3f(0.7f, -0.3f, -0.65f).normalized(), 0.75f},
        {Eigen::Vector3f(0, 0, -1), 0.3f}};
    shoot(4242, a, 0, 0.8f, paper_five_lights(), "a_front.png");
    shoot(4242, a, 30, 0.8f, paper_five_lights(), "a_right.png");
    shoot(4242, a, -30, 0.65f, side_light, "a_left.png");
    shoot(101, b, -30, 0.8f, paper_five_lights(), "b_left.png");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static CliResult reconstruct(const std::string& left, const std::string& right) {
    fs::remove(path("out.glb"));
    return testing::run_headcast(
        "reconstruct --db " + shell_quoted(kDb) + " --build-db -o " + shell_quoted(path("out.glb")) +
            " --texture-size 1024 --frontal " + shell_quoted(path("a_front.png")) + " --left " +
            shell_quoted(path(left)) + " --right " + shell_quoted(path(right)),
        path("stderr.txt"));
  }
  static fs::path dir_;
};
fs::path ReconstructOtherPersonCli::dir_;

TEST_F(ReconstructOtherPersonCli,
       ASideViewOfAnotherPersonIsLeftOutWithAWarningAndTheHeadIsStillWritten) {
  const CliResult r = reconstruct("b_left.png", "a_right.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string warning =
      "'" + path("b_left.png") + "' seems to show a different person than the frontal view";
  EXPECT_NE(r.err.find(warning), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mismatch score"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("going on without it"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(path("a_right.png")), std::string::npos)
      << "the same person's view was flagged: " << r.err;
  EXPECT_TRUE(fs::exists(path("out.glb")));
  EXPECT_GT(fs::file_size(path("out.glb")), 100000u);
  // The summary names the views used: the frontal and the right view, no left one.
  EXPECT_NE(r.out.find("frontal " + path("a_front.png")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right " + path("a_right.png")), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("left "), std::string::npos) << r.out;
}

TEST_F(ReconstructOtherPersonCli, TheSamePersonUnderAnotherLightAndExposureIsKept) {
  const CliResult r = reconstruct("a_left.png", "a_right.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("different person"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("left " + path("a_left.png")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right " + path("a_right.png")), std::string::npos) << r.out;
}

}  // namespace
}  // namespace headcast
