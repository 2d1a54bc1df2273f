// The tracker and the frame selector end to end on the synthetic head turn (frontal hold,
// yaw 0 -> -40 -> +40 -> 0 with a +-5 degree pitch wobble, 15 fps, 640x480), written as an
// MJPG video at test time and read back through capture's file source, as the bundled
// sample and a camera would be.
//
// The subject is the bundled sample's (identity 4242: grey skin, irises on the eyeballs,
// tools/eval/synthetic_head_turn.h). Measured here: mean |yaw error| 1.2 deg; the slots
// keep frames whose TRUE yaw is 0, -29.1 and 27.1 deg. How much that depends on the
// subject (dlib's points are a few pixels off on renders, differently for each face; the
// pose is solved against the ICT neutral, not the subject), over identities 4242 and 1-7:
// mean slot error 1.55 deg, and 5 of the 8 heads have every slot within 3 deg (the worst
// 5.1). With plain grey eyeballs it was 2.05 mean, 9.9 worst, and this subject's -30 slot
// was 3.6 deg off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "capture/frame_source.h"
#include "core/tracking/frame_selector.h"
#include "tests/core/tracking/tracking_support.h"

namespace headcast {
namespace {

using testing::TempDir;

struct HeadTurnRun {
  std::vector<HeadTurnFrame> truth;
  std::vector<TrackedFace> tracked;
  std::array<std::optional<SelectedFrame>, kNumSlots> best;
  TrackerStats stats;
  int slot_events = 0;
};

// Writes the clip, reads it back through capture, tracks and selects.
HeadTurnRun head_turn_run() {
  HeadTurnRun r;
  TempDir dir;
  const std::string path = dir.file("head_turn.avi");
  const SyntheticSubject subject(testing::ict_model(), SubjectSetup{});
  r.truth = testing::write_head_turn_video(path, HeadTurnScript{}, subject);
  FaceTracker tracker = testing::make_tracker();
  FrameSelector selector;
  const auto source = capture::open_frame_source("file:" + path + "?realtime=0");
  capture::Frame frame;
  while (source->read(frame, std::chrono::seconds(5))) {
    r.tracked.push_back(tracker.track(frame.bgr, frame.timestamp_us, frame.sequence));
    r.slot_events += int(selector.offer(frame.bgr, r.tracked.back()).size());
  }
  for (int i = 0; i < kNumSlots; ++i) r.best[i] = selector.best(Slot(i));
  r.stats = tracker.stats();
  return r;
}

// The checks share one run of the pipeline (3 s; CTest runs each TEST in a process of its
// own), so they are sections of one test.
void follows_every_frame_with_few_detections(const HeadTurnRun& r) {
  SCOPED_TRACE("follows every frame with few detections");
  ASSERT_EQ(r.tracked.size(), r.truth.size());
  for (const TrackedFace& t : r.tracked) {
    EXPECT_TRUE(t.found) << "frame " << t.sequence;
    EXPECT_EQ(t.track_id, 1u) << "frame " << t.sequence << ": the face was lost";
  }
  EXPECT_EQ(r.stats.lost, 0u);
  // The first frame plus the safety net every 30 frames: nothing else should fire.
  EXPECT_LE(r.stats.detections, 1 + r.truth.size() / 30 + 1);
  std::printf("detector ran on %llu of %zu frames, re-anchored %llu, refits %llu\n",
              (unsigned long long)r.stats.detections, r.truth.size(),
              (unsigned long long)r.stats.reanchored, (unsigned long long)r.stats.refits);
}

void mean_yaw_error_is_within_three_degrees(const HeadTurnRun& r) {
  SCOPED_TRACE("mean yaw error within 3 degrees");
  ASSERT_EQ(r.tracked.size(), r.truth.size());
  double raw = 0, smoothed = 0, pitch = 0, worst = 0;
  int n = 0;
  for (size_t i = 0; i < r.truth.size(); ++i) {
    const HeadRotation& truth = r.truth[i].rotation;
    ASSERT_LE(std::abs(truth.yaw_deg), 40.001);
    const TrackedFace& t = r.tracked[i];
    ASSERT_TRUE(t.found);
    raw += std::abs(t.pose.yaw_deg - truth.yaw_deg);
    smoothed += std::abs(t.smoothed_pose.yaw_deg - truth.yaw_deg);
    pitch += std::abs(t.pose.pitch_deg - truth.pitch_deg);
    worst = std::max(worst, std::abs(t.pose.yaw_deg - truth.yaw_deg));
    ++n;
  }
  std::printf("mean |yaw error| raw %.2f, smoothed %.2f, worst raw %.2f; mean |pitch error| %.2f deg"
              " (%d frames)\n", raw / n, smoothed / n, worst, pitch / n, n);
  EXPECT_LE(raw / n, 3.0);
  EXPECT_LE(smoothed / n, 3.0);
}

void smoothed_pose_follows_the_turn_without_large_lag(const HeadTurnRun& r) {
  SCOPED_TRACE("smoothed pose without large lag");
  ASSERT_EQ(r.tracked.size(), r.truth.size());
  // The head turns at up to 28 deg/s; a filter that lagged by a third of a second would be
  // ~9 degrees behind. The One-Euro filter stays within a few degrees of the raw pose.
  double worst = 0;
  for (const TrackedFace& t : r.tracked)
    worst = std::max(worst, std::abs(t.smoothed_pose.yaw_deg - t.pose.yaw_deg));
  std::printf("largest |smoothed - raw| yaw: %.2f deg\n", worst);
  EXPECT_LT(worst, 4.0);
}

void selects_a_frame_for_every_slot_near_its_target(const HeadTurnRun& r) {
  SCOPED_TRACE("a frame for every slot near its target");
  const double target[kNumSlots] = {0, -30, 30};
  // The bound: each slot's frame within 3 degrees of its target (true yaw).
  const double true_bound[kNumSlots] = {3, 3, 3};
  for (int i = 0; i < kNumSlots; ++i) {
    ASSERT_TRUE(r.best[i].has_value()) << slot_name(Slot(i));
    const SelectedFrame& s = *r.best[i];
    ASSERT_LT(s.sequence, r.truth.size());
    const double truth = r.truth[s.sequence].rotation.yaw_deg;
    std::printf("slot %-7s frame %3llu: estimated yaw %6.2f, true %6.2f (error to target %5.2f),"
                " score %.3f\n", slot_name(Slot(i)), (unsigned long long)s.sequence,
                s.pose.yaw_deg, truth, truth - target[i], s.score);
    // The selector's own job: the kept frame is where the tracker says the target is.
    EXPECT_NEAR(s.pose.yaw_deg, target[i], 2.0) << slot_name(Slot(i));
    EXPECT_NEAR(truth, target[i], true_bound[i]) << slot_name(Slot(i));
    EXPECT_FALSE(s.image.empty());
    EXPECT_GT(s.score, 0.3) << slot_name(Slot(i));
  }
  // A slot is replaced only when clearly better: a handful of events, not one per frame.
  EXPECT_LT(r.slot_events, 40);
}

TEST(HeadTurnTracking, TracksPosesAndSelectsTheThreeViews) {
  const HeadTurnRun r = head_turn_run();
  follows_every_frame_with_few_detections(r);
  mean_yaw_error_is_within_three_degrees(r);
  smoothed_pose_follows_the_turn_without_large_lag(r);
  selects_a_frame_for_every_slot_near_its_target(r);
}

}  // namespace
}  // namespace headcast
