// headcastd on a V4L2 camera: the real ioctl/mmap capture path against the LD_PRELOAD
// emulator of tools/v4l2_emulator (ctest preloads it), playing the rendered head-turn clip.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;

TEST(V4l2Daemon, ReconstructsThePersonOnTheEmulatedCamera) {
  if (dlsym(RTLD_DEFAULT, "headcast_v4l2_emu_control") == nullptr)
    GTEST_FAIL() << "needs the V4L2 emulator: run through ctest, or with "
                    "LD_PRELOAD=<build>/tools/v4l2_emulator/libheadcast_v4l2_emulator.so";
  setenv("HEADCAST_V4L2_EMU_SOURCE", head_turn_clip().c_str(), 1);
  setenv("HEADCAST_V4L2_EMU_FPS", "10", 1);
  service::DaemonConfig c = test_config();
  c.source = "v4l2:/dev/video-emu?width=640&height=480&fps=10&format=mjpeg";
  service::Daemon d(c);
  RecordingSubscriber sub(d.port());
  const std::string id = sub.wait_for_complete_session(40s);
  ASSERT_FALSE(id.empty()) << "no complete session from the emulated camera";
  int meshes = 0;
  for (const auto& e : sub.events_of(id)) meshes += e.kind == v1::AvatarUpdate::kMesh;
  EXPECT_GE(meshes, 1);
  grpc::ClientContext ctx;
  v1::Stats s;
  ASSERT_TRUE(stub(d.port())->GetStats(&ctx, {}, &s).ok());
  EXPECT_NE(s.source().find("v4l2"), std::string::npos) << s.source();
  EXPECT_GT(s.frames_captured(), 10u);
}

}  // namespace
}  // namespace headcast::e2e
