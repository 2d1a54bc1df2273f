// One person per session (issue 13): a clip of person A followed without a gap by person
// B and then A again gives three sessions, each made only from its own person's frames,
// checked against the clip's ground truth (which frame shows whom).
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>
#include <set>

#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/model/face_model.h"
#include "core/render/camera.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "core/texture/texture_evaluation.h"
#include "tools/eval/synthetic_head_turn.h"
#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;

struct Person {
  uint64_t identity_seed;
  SkinRecipe skin;
};

// Two ICT identities with different skin: A light with freckles, B darker and smooth.
Person person_a() {
  Person p{4242, {}};
  p.skin.freckles = 1500;
  p.skin.seed = 11;
  return p;
}
Person person_b() {
  Person p{1234, {}};
  p.skin.base = cv::Vec3b(70, 100, 150);
  p.skin.cheeks = cv::Vec3b(70, 85, 160);
  p.skin.lips = cv::Vec3b(80, 70, 130);
  p.skin.seed = 99;
  return p;
}

constexpr int kSegmentFrames = 40;  // per person: 1 s frontal hold + a 3 s turn at 10 fps

// The clip A | B | A, then 8 empty frames (longer than the gone timeout: the last
// session ends). Frame i shows segment i / kSegmentFrames.
const std::string& a_b_a_clip() {
  static const std::string path = [] {
    const std::string p = scratch_dir() + "/a_b_a.avi";
    const FaceModel model = FaceModel::load_default();
    HeadTurnScript script;
    script.fps = 10;
    script.hold_s = 1.0;
    script.sweep_s = 3.0;
    script.max_yaw_deg = 35;
    script.pitch_wobble_deg = 3;
    const std::vector<HeadTurnFrame> turn = head_turn_frames(script);
    const cv::Vec3b wall(120, 110, 90);
    cv::VideoWriter out(p, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(640, 480));
    for (const Person& person : {person_a(), person_b(), person_a()}) {
      const std::vector<float> head =
          sample_database_heads(model, 1, person.identity_seed)[0].vertices;
      const cv::Mat skin = make_skin_texture(face_uv_layout(model, 512), person.skin);
      RenderOptions lit;
      lit.background = wall;
      for (int i = 0; i < kSegmentFrames; ++i) {
        const HeadRotation r = turn[std::min<size_t>(i, turn.size() - 1)].rotation;
        const Camera cam =
            Camera::looking_at_head(640, 480, 53.13, 50, face_centre(model, head), r);
        out.write(render_textured_head(model, head, skin, cam, lit));
      }
    }
    const cv::Mat empty(480, 640, CV_8UC3, cv::Scalar(wall[0], wall[1], wall[2]));
    for (int i = 0; i < 8; ++i) out.write(empty);
    return p;
  }();
  return path;
}

TEST(OnePersonPerSession, PersonAThenBThenAWithoutAGapGivesThreeSessionsEachFromItsOwnFrames) {
  service::DaemonConfig c = test_config();
  c.source = "file:" + a_b_a_clip() + "?realtime=1";
  c.texture_size = 0;  // shapes are enough here; textures would only slow 2 shared cores
  service::Daemon d(c);
  // The clip is over when the camera counts as gone (health NOT_SERVING), and then every
  // session it started has finished.
  std::vector<v1::SessionInfo> sessions;
  const auto end = std::chrono::steady_clock::now() + 180s;
  bool over = false;
  while (!over && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(200ms);
    grpc::ClientContext sctx;
    v1::Stats stats;
    ASSERT_TRUE(stub(d.port())->GetStats(&sctx, {}, &stats).ok());
    over = stats.frames_captured() > 0 && !stats.camera_ok() && stats.sessions_started() > 0 &&
           stats.sessions_finished() == stats.sessions_started();
  }
  ASSERT_TRUE(over) << "the clip did not end with every session finished";
  {
    grpc::ClientContext ctx;
    v1::ListSessionsResponse list;
    ASSERT_TRUE(stub(d.port())->ListSessions(&ctx, {}, &list).ok());
    sessions.assign(list.sessions().begin(), list.sessions().end());
  }
  // Sessions with slot frames, each mapped to the segments its frames come from.
  std::vector<std::set<int>> segments_of_session;
  for (const auto& s : sessions) {
    if (s.slot_frame_sequences().empty()) continue;
    std::set<int> seg;
    for (const uint64_t f : s.slot_frame_sequences())
      seg.insert(static_cast<int>(f / kSegmentFrames));
    segments_of_session.push_back(seg);
    EXPECT_EQ(seg.size(), 1u) << "session " << s.session_id() << " mixes frames of two people";
    EXPECT_GT(s.mesh_version(), 0u) << "session " << s.session_id() << " made an avatar";
  }
  ASSERT_EQ(segments_of_session.size(), 3u) << "A, B, A: three sessions";
  for (int i = 0; i < 3; ++i) EXPECT_EQ(*segments_of_session[i].begin(), i) << "session " << i;
  grpc::ClientContext sctx;
  v1::Stats stats;
  ASSERT_TRUE(stub(d.port())->GetStats(&sctx, {}, &stats).ok());
  EXPECT_GE(stats.person_changes(), 2u);
}

}  // namespace
}  // namespace headcast::e2e
