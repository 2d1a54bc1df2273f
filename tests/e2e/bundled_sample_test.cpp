// headcastd on the README's default source, the bundled sample video
// (data/samples/head_turn.avi) played as a real-time virtual camera: a subscriber receives
// the topology, then a first mesh within seconds of the opening frontal hold, then its
// texture.
#include <gtest/gtest.h>

#include <iostream>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;
using Kind = v1::AvatarUpdate::KindCase;

TEST(BundledSample, TheDefaultSourceGivesTopologyMeshesAndTexture) {
  service::DaemonConfig c = test_config();
  c.source = "file:" HEADCAST_TEST_DATA_DIR "/samples/head_turn.avi?realtime=1&loop=1";
  service::Daemon daemon(c);
  RecordingSubscriber sub(daemon.port());
  // The clip is 10 s: a frontal hold, then -40..+40 degrees and back. Both side views have
  // passed by 8 s; allow for a loaded machine.
  const auto deadline = std::chrono::steady_clock::now() + 25s;
  bool topology = false, mesh = false, texture = false;
  while (std::chrono::steady_clock::now() < deadline && !(topology && mesh && texture)) {
    std::this_thread::sleep_for(200ms);
    for (const auto& e : sub.events()) {
      topology = topology || e.kind == Kind::kTopology;
      mesh = mesh || (topology && e.kind == Kind::kMesh);
      texture = texture || (mesh && e.kind == Kind::kTexture);
    }
  }
  sub.cancel();
  sub.finish();
  EXPECT_TRUE(topology) << "no topology from the bundled sample";
  EXPECT_TRUE(mesh) << "no mesh after the topology";
  EXPECT_TRUE(texture) << "no texture after the first mesh";
  double first_mesh_latency = -1;
  for (const auto& e : sub.events())
    if (e.kind == Kind::kMesh) {
      first_mesh_latency = e.latency_ms;
      break;
    }
  std::cout << "[ e2e ] bundled sample: first mesh delivered " << first_mesh_latency
            << " ms after it was ready\n";
}

}  // namespace
}  // namespace headcast::e2e
