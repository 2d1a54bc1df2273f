// The texture path of the stream, with a stand-in texture maker (a 2048x2048 noisy skin
// JPEG of ~1.5 MB, so it must travel in several chunks) plugged into headcastd the way
// the texture pipeline is: every version is textured, each new side view retextures.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;

AvatarTextures noisy_skin(const std::vector<float>&, const AvatarSlots& slots) {
  cv::Mat img(2048, 2048, CV_8UC3, cv::Scalar(120, 150, 205));
  cv::Mat noise(img.size(), CV_8SC3);
  cv::RNG rng(static_cast<uint64_t>(slots.filled()));
  rng.fill(noise, cv::RNG::NORMAL, 0, 12);
  cv::add(img, noise, img, cv::noArray(), CV_8UC3);
  std::vector<uint8_t> jpg;
  cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_QUALITY, 90});
  return {{"skin", ExportTexture{"image/jpeg", jpg}}};
}

TEST(TextureStream, TexturesArriveInChunksAfterTheirMeshAndTheGlbValidates) {
  service::Daemon d(test_config(), [](const std::vector<float>& v, const AvatarSlots& s) {
    return std::optional<AvatarTextures>(noisy_skin(v, s));
  });
  // watch: topology, mesh, texture; the watch-built GLB (textured, from the wire alone).
  const std::string out = scratch_dir() + "/texture_watch";
  const std::string cmd = "timeout 60 '" + std::string(HEADCAST_TEST_BINARY_DIR) +
                          "/client/headcast' watch " + address(d.port()) + " --out '" + out +
                          "' --json --exit-when-finished --no-rig";
  std::string text;
  ASSERT_EQ(run_command(cmd, text), 0) << text;
  EXPECT_NE(text.find("\"event\":\"texture\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"material\":\"skin\""), std::string::npos) << text;
  const size_t mesh = text.find("\"event\":\"mesh\""), tex = text.find("\"event\":\"texture\"");
  EXPECT_LT(mesh, tex);
  // The final status comes after the final version's data (the watch stops at it): sent
  // before them, a finish that woke the stream together with the last texture cut it off.
  EXPECT_LT(text.rfind("\"event\":\"texture\""), text.find("\"state\":\"FINISHED\"")) << text;
  std::string id;
  {
    const size_t k = text.rfind("\"session\":\"");
    ASSERT_NE(k, std::string::npos);
    id = text.substr(k + 11, text.find('"', k + 11) - k - 11);
  }
  std::string log;
  EXPECT_EQ(gltf_validator_errors(out + "/" + id + ".glb", log), 0) << log;
  EXPECT_NE(log.find("image/jpeg"), std::string::npos) << "the wire GLB carries the texture";
}

}  // namespace
}  // namespace headcast::e2e
