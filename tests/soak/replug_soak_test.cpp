// Soak: the emulated V4L2 camera (tools/v4l2_emulator, preloaded by ctest) unplugged and
// plugged back every 20 s while headcastd tracks the person on it. Each time, health goes
// NOT_SERVING while it is gone and SERVING once it is back, and tracking resumes: the
// time from plug to the next pose with a face is measured from WatchPose events and
// printed (the target is 2 s; the assertion only has a generous deadline, as timings on a
// shared CI machine are no test). 2 cycles here, 15 with HEADCAST_SOAK_FULL=1.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "tests/e2e/e2e_support.h"
#include "tests/soak/soak_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using ControlFn = int (*)(const char*);

TEST(Soak, CameraUnpluggedAndReplugged) {
  const auto control =
      reinterpret_cast<ControlFn>(dlsym(RTLD_DEFAULT, "headcast_v4l2_emu_control"));
  if (control == nullptr)
    GTEST_SKIP() << "needs the V4L2 emulator: run through ctest (it preloads tools/v4l2_emulator)";
  setenv("HEADCAST_V4L2_EMU_SOURCE", head_turn_clip().c_str(), 1);
  setenv("HEADCAST_V4L2_EMU_FPS", "10", 1);
  service::DaemonConfig c = test_config();
  c.source = "v4l2:/dev/video-emu?width=640&height=480&fps=10&format=mjpeg";
  c.texture_size = 0;
  service::Daemon d(c);

  // Every pose event, with its arrival time.
  std::mutex mutex;
  std::vector<std::pair<Clock::time_point, bool>> poses;
  grpc::ClientContext wctx;
  std::thread watcher([&] {
    auto reader = stub(d.port())->WatchPose(&wctx, {});
    v1::Pose p;
    while (reader->Read(&p)) {
      std::lock_guard<std::mutex> lock(mutex);
      poses.emplace_back(Clock::now(), p.found());
    }
    reader->Finish();
  });
  auto face_since = [&](Clock::time_point t) -> std::optional<Clock::time_point> {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [when, found] : poses)
      if (when >= t && found) return when;
    return std::nullopt;
  };
  auto wait_for = [](auto&& done, std::chrono::seconds limit) {
    const auto end = Clock::now() + limit;
    while (!done() && Clock::now() < end) std::this_thread::sleep_for(20ms);
    return done();
  };
  ASSERT_TRUE(wait_for([&] { return face_since(Clock::time_point{}).has_value(); }, 60s))
      << "never tracked";

  const int cycles = soak::full() ? 15 : 2;
  std::vector<double> resume_ms;
  for (int i = 0; i < cycles; ++i) {
    const auto cycle_start = Clock::now();
    ASSERT_EQ(control("unplug"), 0);
    EXPECT_TRUE(wait_for([&] { return health_status(d.port(), "") == 2; }, 30s))
        << "NOT_SERVING while unplugged";
    // Unplugged for a few seconds, then back; the cycle is 20 s in all.
    std::this_thread::sleep_until(cycle_start + 5s);
    const auto plugged = Clock::now();
    ASSERT_EQ(control("plug"), 0);
    ASSERT_TRUE(wait_for([&] { return face_since(plugged).has_value(); }, 30s))
        << "tracking never resumed";
    resume_ms.push_back(
        std::chrono::duration<double, std::milli>(*face_since(plugged) - plugged).count());
    EXPECT_TRUE(wait_for([&] { return health_status(d.port(), "") == 1; }, 30s))
        << "SERVING once back";
    std::this_thread::sleep_until(cycle_start + 20s);
  }
  wctx.TryCancel();
  watcher.join();
  grpc::ClientContext sctx;
  v1::Stats st;
  ASSERT_TRUE(stub(d.port())->GetStats(&sctx, {}, &st).ok());
  EXPECT_GE(st.camera_losses(), static_cast<uint64_t>(cycles));
  EXPECT_EQ(st.exceptions_caught(), 0u);
  std::string list;
  for (double ms : resume_ms) list += std::to_string(static_cast<int>(ms)) + " ";
  std::printf(
      "soak replug: %d cycles, tracking resumed after [ %s] ms (max %.0f ms; target 2000)\n",
      cycles, list.c_str(), *std::max_element(resume_ms.begin(), resume_ms.end()));
  RecordProperty("resume_ms_max",
                 static_cast<int>(*std::max_element(resume_ms.begin(), resume_ms.end())));
}

}  // namespace
}  // namespace headcast::e2e
