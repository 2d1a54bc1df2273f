// The bundled sample video (data/samples/head_turn.avi, the README's default source) and
// its pose sidecar are what tools/make_head_turn_video makes from the current code: same
// frame count and times, same pictures (up to JPEG loss), same poses.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "capture/frame_source.h"
#include "tests/core/tracking/tracking_support.h"

namespace headcast {
namespace {

const std::string kVideo = std::string(HEADCAST_TEST_DATA_DIR) + "/samples/head_turn.avi";
const std::string kSidecar = std::string(HEADCAST_TEST_DATA_DIR) + "/samples/head_turn.json";

TEST(BundledSample, MatchesTheGeneratorAndItsSidecar) {
  std::ifstream in(kSidecar);
  ASSERT_TRUE(in) << "missing " << kSidecar;
  const nlohmann::json side = nlohmann::json::parse(in);
  const std::vector<HeadTurnFrame> script = head_turn_frames(HeadTurnScript{});
  ASSERT_EQ(side["frames"].size(), script.size());
  EXPECT_EQ(side["width"], 640);
  EXPECT_EQ(side["height"], 480);

  SubjectSetup setup;
  setup.identity_seed = side["subject"]["identity_seed"];
  const SyntheticSubject subject(testing::ict_model(), setup);
  const auto source = capture::open_frame_source("file:" + kVideo + "?realtime=0");
  capture::Frame frame;
  size_t n = 0;
  while (source->read(frame, std::chrono::seconds(5))) {
    ASSERT_LT(n, script.size());
    const nlohmann::json& f = side["frames"][n];
    EXPECT_EQ(f["timestamp_us"], script[n].timestamp_us);
    EXPECT_NEAR(f["yaw"].get<double>(), script[n].rotation.yaw_deg, 1e-3);
    EXPECT_NEAR(f["pitch"].get<double>(), script[n].rotation.pitch_deg, 1e-3);
    if (n % 50 == 0) {  // a few frames re-rendered: the pictures are the code's
      const HeadRender r = subject.render(script[n].rotation);
      EXPECT_GT(cv::PSNR(frame.bgr, r.image), 30) << "frame " << n;
      EXPECT_NEAR(f["landmarks"][30][0].get<double>(), r.landmarks[30].x, 0.01) << "frame " << n;
    }
    ++n;
  }
  EXPECT_EQ(n, script.size());
}

}  // namespace
}  // namespace headcast
