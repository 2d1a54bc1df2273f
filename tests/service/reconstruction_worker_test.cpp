// service/reconstruction_worker: its rule. A job publishes its new shape at once; the
// texture of that shape comes next only when no newer job of the session waits (that job
// brings another shape), except for a finishing session, whose last job makes all it can.
// And the worker runs nicer than the camera path.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "core/avatar/avatar_topology.h"
#include "core/fitting/landmark_fit.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"
#include "core/shape/shape_methods.h"
#include "service/reconstruction_worker.h"
#include "service/session_archive.h"

namespace headcast::service {
namespace {

int this_thread_nice() {
  errno = 0;
  return ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)));
}

struct Rig {
  FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  LandmarkFitter fitter{model};
  ShapeMethods methods{fitter};
  AvatarTopology topology = AvatarTopology::build(model);
  DaemonStats stats;
  AvatarHub hub{stats};
  SessionArchive archive{model, hub, AvatarStoreConfig{}, stats};

  // The neutral head seen frontally, as the selector would hand it over.
  SelectedFrame frontal() const {
    HeadRenderSetup s;
    const HeadRender r = render_head(model, model.neutral(), s, visible_surface_mask(model));
    SelectedFrame f;
    f.image = r.image;
    f.landmarks.points = r.landmarks;
    f.intrinsics = {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy};
    return f;
  }
  ReconstructionJob job(const std::string& session, uint64_t frontal_revision,
                        bool finish = false) const {
    ReconstructionJob j;
    j.session_id = session;
    j.slots.best[static_cast<int>(Slot::kFrontal)] = frontal();
    j.slots.revision[static_cast<int>(Slot::kFrontal)] = frontal_revision;
    j.finish = finish;
    j.first_frontal = std::chrono::steady_clock::now();
    return j;
  }
  void start_session(const std::string& id) {
    hub.update(
        id, [](SessionView& v) { v.state = SessionState::kLive; }, true);
  }
  // Waits up to 60 s for `done` on session `id`'s record.
  template <typename F>
  SessionPtr wait_for(const std::string& id, F&& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      if (SessionPtr s = hub.find(id); s && done(*s)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return hub.find(id);
  }
};

const AvatarVersion* version_of(const SessionPtr& s) {
  return s && s->version ? &s->version->avatar() : nullptr;
}

TEST(ReconstructionWorker, PublishesTheShapeThenItsTextureOnAThreadNicerThanTheCameraPath) {
  Rig rig;
  std::atomic<int> textures{0}, texture_nice{-100};
  ReconstructionConfig config;
  config.texture = [&](const std::vector<float>&, const AvatarSlots&) {
    texture_nice = this_thread_nice();
    ++textures;
    return std::optional<AvatarTextures>(AvatarTextures{});
  };
  ReconstructionWorker worker(rig.methods, rig.topology, rig.hub, rig.archive, rig.stats, config,
                              {});
  worker.start();
  rig.start_session("s1");
  worker.submit(rig.job("s1", 1));
  const SessionPtr s = rig.wait_for("s1", [](const SessionView& v) {
    return v.version && v.version->avatar().texture_version == 1;
  });
  worker.stop();
  ASSERT_TRUE(version_of(s));
  EXPECT_EQ(version_of(s)->mesh_version, 1u);
  EXPECT_EQ(version_of(s)->texture_version, 1u);
  EXPECT_EQ(version_of(s)->texture_mesh_version, 1u);
  EXPECT_EQ(textures, 1);
  EXPECT_EQ(rig.stats.reconstructions, 2u);  // the shape and its texture: two versions
  EXPECT_EQ(texture_nice, std::min(19, this_thread_nice() + 10));
}

TEST(ReconstructionWorker, ANewerJobWaitingSupersedesTheTextureOfTheOlderShape) {
  Rig rig;
  std::atomic<int> textures{0};
  std::atomic<uint64_t> textured_revision{0};
  ReconstructionConfig config;
  config.texture = [&](const std::vector<float>&, const AvatarSlots& slots) {
    ++textures;
    textured_revision = slots.revision[static_cast<int>(Slot::kFrontal)];
    return std::optional<AvatarTextures>(AvatarTextures{});
  };
  ReconstructionWorker* w = nullptr;
  std::atomic<int> shapes{0};
  // A better frontal frame arrives while the first shape is being published.
  auto new_shape = [&](const std::string&, std::shared_ptr<const std::vector<float>>,
                       std::optional<LiveExpression::NeutralFrame>) {
    if (++shapes == 1) w->submit(rig.job("s1", 2));
  };
  ReconstructionWorker worker(rig.methods, rig.topology, rig.hub, rig.archive, rig.stats, config,
                              new_shape);
  w = &worker;
  worker.start();
  rig.start_session("s1");
  worker.submit(rig.job("s1", 1));
  const SessionPtr s = rig.wait_for("s1", [](const SessionView& v) {
    return v.version && v.version->avatar().texture_version >= 1;
  });
  worker.stop();
  ASSERT_TRUE(version_of(s));
  EXPECT_EQ(shapes, 2);
  EXPECT_EQ(textures, 1) << "the first shape's texture was made although a newer job waited";
  EXPECT_EQ(textured_revision, 2u);
  EXPECT_EQ(version_of(s)->mesh_version, 2u);
  EXPECT_EQ(version_of(s)->texture_mesh_version, 2u);
}

TEST(ReconstructionWorker, AFinishingSessionGetsItsTextureEvenWhenTheNextPersonsJobWaits) {
  Rig rig;
  std::atomic<int> textures{0};
  ReconstructionConfig config;
  config.texture = [&](const std::vector<float>&, const AvatarSlots&) {
    ++textures;
    return std::optional<AvatarTextures>(AvatarTextures{});
  };
  ReconstructionWorker* w = nullptr;
  std::atomic<int> shapes{0};
  // The next person steps in while the leaving one's last shape is published.
  auto new_shape = [&](const std::string& session, std::shared_ptr<const std::vector<float>>,
                       std::optional<LiveExpression::NeutralFrame>) {
    if (session == "s1" && ++shapes == 1) w->submit(rig.job("s2", 1));
  };
  ReconstructionWorker worker(rig.methods, rig.topology, rig.hub, rig.archive, rig.stats, config,
                              new_shape);
  w = &worker;
  rig.start_session("s1");
  rig.start_session("s2");
  worker.start();
  worker.submit(rig.job("s1", 1, true));
  const SessionPtr s1 =
      rig.wait_for("s1", [](const SessionView& v) { return v.state == SessionState::kFinished; });
  rig.wait_for("s2", [](const SessionView& v) {
    return v.version && v.version->avatar().texture_version >= 1;
  });
  worker.stop();
  ASSERT_TRUE(version_of(s1));
  EXPECT_EQ(s1->state, SessionState::kFinished);
  EXPECT_EQ(version_of(s1)->texture_version, 1u)
      << "the finished avatar lost its texture to the next person";
  EXPECT_EQ(textures, 2);
}

// A reset is marked in the record by the operator's call at once; marking it again changes
// nothing and is not counted as another finished session.
TEST(SessionArchive, AResetIsMarkedOnceHoweverOftenItIsMarked) {
  Rig rig;
  rig.start_session("s1");
  const SessionPtr first = rig.archive.discard("s1");
  ASSERT_TRUE(first);
  EXPECT_EQ(first->state, SessionState::kDiscarded);
  EXPECT_EQ(rig.stats.sessions_finished, 1u);
  const SessionPtr again = rig.archive.discard("s1");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->state, SessionState::kDiscarded);
  EXPECT_EQ(again->ended_unix_ms, first->ended_unix_ms);
  EXPECT_EQ(rig.stats.sessions_finished, 1u);
  EXPECT_FALSE(rig.archive.discard("unknown")) << "a session the hub does not have";
}

}  // namespace
}  // namespace headcast::service
