// Soak: 100 subscribers churning (90 come and go, 10 stay) while a phone pushes the clip's
// person with one bad frame in ten (a JPEG declaring 40000x40000, a truncated one,
// garbage, in turn). At the end: no crash, every refusal counted, resident memory within
// 10 % of its value after the warm-up, and every subscriber that stayed got the final
// version. 40 s of churn here (CI), 10 minutes with HEADCAST_SOAK_FULL=1.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>

#include "tests/capture/jpeg_craft.h"
#include "tests/e2e/e2e_support.h"
#include "tests/soak/soak_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::vector<std::string> person_frames() {
  cv::VideoCapture clip(head_turn_clip());
  std::vector<std::string> out;
  for (cv::Mat f; clip.read(f);) {
    std::vector<uint8_t> b;
    cv::imencode(".jpg", f, b, {cv::IMWRITE_JPEG_QUALITY, 85});
    out.emplace_back(b.begin(), b.end());
  }
  out.resize(10);  // the person only: without the empty frames the session never ends
  return out;
}

TEST(Soak, HundredChurningSubscribersAndAPusherWithOneBadFrameInTen) {
  const auto churn_for = soak::full() ? std::chrono::seconds(600) : std::chrono::seconds(40);
  const std::string wall_dir = scratch_dir() + "/soak_wall";
  std::filesystem::create_directories(wall_dir);
  cv::imwrite(wall_dir + "/wall.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 90)));
  service::DaemonConfig c = test_config();
  c.source = "images:" + wall_dir + "?loop=1&fps=10";  // a camera without anyone
  c.gone_timeout_s = 1.0;
  service::Daemon d(c);

  const std::vector<std::string> good = person_frames();
  const std::string good0 = good[0];
  const std::vector<std::string> bad = {capture::testing::jpeg_declaring(40000, 40000),
                                        good0.substr(0, good0.size() / 2), "not a JPEG"};
  std::atomic<bool> pushing{true};
  std::atomic<uint64_t> sent_good{0}, sent_bad{0}, acked_ok{0};
  std::thread pusher([&] {
    grpc::ClientContext ctx;
    auto stream = stub(d.port())->PushFrames(&ctx);
    uint64_t seq = 0;
    while (pushing) {
      const bool is_bad = seq % 10 == 9;
      v1::PushedFrame f;
      f.set_jpeg(is_bad ? bad[(seq / 10) % bad.size()] : good[seq % good.size()]);
      f.set_sequence(++seq);
      if (!stream->Write(f)) break;
      v1::FrameAck ack;
      if (!stream->Read(&ack)) break;
      (is_bad ? sent_bad : sent_good)++;
      acked_ok += ack.code() == 0;
      // ~10 fps, never catching up in a burst: the rate limit (60 fps) must not be what
      // refuses a frame here, or the counts below could not be exact.
      std::this_thread::sleep_for(100ms);
    }
    stream->WritesDone();
    stream->Finish();
  });

  std::vector<std::unique_ptr<RecordingSubscriber>> steady;
  for (int i = 0; i < 10; ++i) steady.push_back(std::make_unique<RecordingSubscriber>(d.port()));
  std::atomic<bool> churning{true};
  std::atomic<uint64_t> churned{0};
  std::vector<std::thread> churners;
  for (int i = 0; i < 90; ++i) {
    churners.emplace_back([&, i] {
      std::mt19937 rng(1000 + i);
      while (churning) {
        RecordingSubscriber s(d.port());
        const auto stay = std::chrono::milliseconds(300 + rng() % 2700);
        const auto until = Clock::now() + stay;
        while (churning && Clock::now() < until) std::this_thread::sleep_for(50ms);
        s.cancel();
        s.finish();
        ++churned;
      }
    });
  }
  const auto start = Clock::now();
  std::this_thread::sleep_until(start + churn_for / 4);  // the soak's own duration, not a sync
  const double rss_warm = soak::rss_mib();
  std::this_thread::sleep_until(start + churn_for);
  const double rss_end = soak::rss_mib();
  churning = false;
  for (auto& t : churners) t.join();
  pushing = false;
  pusher.join();

  // The session ends (no more frames); every steady subscriber gets its final version.
  grpc::ClientContext lctx;
  v1::ListSessionsResponse list;
  std::string last;
  for (int i = 0; i < 600 && last.empty(); ++i) {
    grpc::ClientContext ctx;
    list.Clear();
    ASSERT_TRUE(stub(d.port())->ListSessions(&ctx, {}, &list).ok());
    bool live = false;
    for (const auto& s : list.sessions()) live = live || s.state() == v1::LIVE;
    if (!live && list.sessions_size() > 0)
      last = list.sessions(list.sessions_size() - 1).session_id();
    else
      std::this_thread::sleep_for(100ms);
  }
  ASSERT_FALSE(last.empty()) << "the last session never finished";
  const uint64_t final_mesh = list.sessions(list.sessions_size() - 1).mesh_version();
  EXPECT_GT(final_mesh, 0u);
  for (auto& s : steady) {
    ASSERT_TRUE(s->wait_for_finished(last, 60s)) << "a steady subscriber missed the end";
    uint64_t newest = 0;
    for (const auto& e : s->events_of(last))
      if (e.kind == v1::AvatarUpdate::kMesh) newest = std::max(newest, e.version);
    EXPECT_EQ(newest, final_mesh) << "a steady subscriber did not get the final version";
  }
  grpc::ClientContext sctx;
  v1::Stats st;
  ASSERT_TRUE(stub(d.port())->GetStats(&sctx, {}, &st).ok());
  const auto& refused = st.frames_refused_by_reason();
  EXPECT_EQ(refused.at("push/too_large") + refused.at("push/corrupt") +
                refused.at("push/not_jpeg") + refused.at("push/bad_header"),
            sent_bad.load());
  EXPECT_EQ(acked_ok.load(), sent_good.load());
  EXPECT_EQ(st.exceptions_caught(), 0u);
  std::printf(
      "soak churn: %.0f s, %llu subscriptions churned, %llu good + %llu bad frames pushed, "
      "rss %.1f MiB after warm-up, %.1f MiB at the end (%+.1f %%), update latency p99 %.1f ms, "
      "%llu updates sent, %llu versions skipped\n",
      std::chrono::duration<double>(churn_for).count(),
      static_cast<unsigned long long>(churned.load()),
      static_cast<unsigned long long>(sent_good.load()),
      static_cast<unsigned long long>(sent_bad.load()), rss_warm, rss_end,
      100.0 * (rss_end - rss_warm) / rss_warm, st.update_latency_p99_ms(),
      static_cast<unsigned long long>(st.updates_sent()),
      static_cast<unsigned long long>(st.versions_skipped()));
  EXPECT_LE(rss_end, rss_warm * 1.10) << "resident memory grew by more than 10 % after the warm-up";
  for (auto& s : steady) s->cancel();
}

}  // namespace
}  // namespace headcast::e2e
