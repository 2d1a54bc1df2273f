// The bundled side stills (data/samples/left.jpg, right.jpg): cut from the sample video at
// the frames whose true yaw (head_turn.json, the renderer's pose) is nearest -30 / +30, the
// detector finds them turned that way, and the three-photo reconstruction runs on them.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/client/cli_runner.h"

namespace headcast::testing {
namespace {

const std::string kSamples = HEADCAST_TEST_DATA_DIR "/samples";

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(BundledStills, TheirRecordedPoseIsTheVideosTruePoseNearThirtyDegrees) {
  const nlohmann::json stills = read_json(kSamples + "/side_stills.json");
  const nlohmann::json video = read_json(kSamples + "/head_turn.json");
  for (const auto& [side, target] : {std::pair<const char*, double>{"left", -30}, {"right", 30}}) {
    const nlohmann::json& s = stills[side];
    const nlohmann::json& frame = video["frames"][s["frame"].get<int>()];
    EXPECT_EQ(s["yaw"], frame["yaw"]) << side;
    EXPECT_EQ(s["pitch"], frame["pitch"]) << side;
    EXPECT_NEAR(s["yaw"].get<double>(), target, 1.0) << side;
    EXPECT_EQ(s["file"], std::string(side) + ".jpg");
  }
}

TEST(BundledStills, TheDetectorSeesThemTurnedTheWayTheySay) {
  const std::filesystem::path dir = make_test_dir("bundled_stills");
  const CliResult r = run_headcast("landmarks --json " + shell_quoted(kSamples + "/left.jpg") +
                                       " " + shell_quoted(kSamples + "/right.jpg"),
                                   (dir / "err").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json stills = read_json(kSamples + "/side_stills.json");
  ASSERT_EQ(j["images"].size(), 2u);
  const char* sides[] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(j["images"][i]["faces"].size(), 1u) << sides[i];
    // dlib's landmarks on a side view: within 8 degrees of the true yaw (docs/EVALUATION.md).
    EXPECT_NEAR(j["images"][i]["faces"][0]["yaw"].get<double>(),
                stills[sides[i]]["yaw"].get<double>(), 8.0)
        << sides[i];
  }
}

TEST(BundledStills, TheThreePhotoQuickStartCommandWorks) {
  const std::filesystem::path dir = make_test_dir("bundled_stills_reconstruct");
  const std::string glb = (dir / "head3.glb").string();
  const CliResult r =
      run_headcast("reconstruct --frontal " + shell_quoted(kSamples + "/frontal.jpg") + " --left " +
                       shell_quoted(kSamples + "/left.jpg") + " --right " +
                       shell_quoted(kSamples + "/right.jpg") + " -o " + shell_quoted(glb) +
                       " --texture-size 512",
                   (dir / "err").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << "both side views are used: " << r.err;
  const nlohmann::json gltf = glb_json(glb);
  ASSERT_TRUE(gltf.is_object());
  EXPECT_EQ(gltf["meshes"][0]["primitives"][0]["targets"].size(), 53u);
}

}  // namespace
}  // namespace headcast::testing
