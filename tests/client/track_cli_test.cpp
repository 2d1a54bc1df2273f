// `headcast track` as a user runs it, on the bundled sample video (data/samples/head_turn.avi,
// 150 frames of the synthetic head turn; head_turn.json beside it holds the true pose of
// every frame): the --json-lines stream (one object per frame, slot events after the frame
// that caused them), --frames, the readable output, and the messages for bad sources.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/client/cli_runner.h"

namespace {

using headcast::testing::CliResult;
using headcast::testing::shell_quoted;
using Json = nlohmann::ordered_json;

const std::string kSample = std::string(HEADCAST_TEST_DATA_DIR) + "/samples/head_turn.avi";
const std::string kTruth = std::string(HEADCAST_TEST_DATA_DIR) + "/samples/head_turn.json";
// Every frame as fast as it decodes, not at the clip's 15 fps.
const std::string kSampleUri = "file:" + kSample + "?realtime=0";

class TrackCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = headcast::testing::make_test_dir("headcast_track_cli");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  CliResult run(const std::string& args) const {
    return headcast::testing::run_headcast("track " + args, (dir_ / "stderr.txt").string());
  }

  std::filesystem::path dir_;
};

std::vector<std::string> keys(const Json& j) {
  std::vector<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.push_back(it.key());
  return k;
}

// One parsed object per output line; a line that is not JSON fails the test.
std::vector<Json> json_lines(const std::string& out) {
  std::vector<Json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    try {
      lines.push_back(Json::parse(line));
    } catch (const nlohmann::json::exception& e) {
      ADD_FAILURE() << "not a JSON line: " << line << " (" << e.what() << ")";
    }
  }
  return lines;
}

std::vector<Json> events_of(const std::vector<Json>& lines, const std::string& event) {
  std::vector<Json> out;
  for (const Json& j : lines)
    if (j.value("event", "") == event) out.push_back(j);
  return out;
}

Json sample_truth() {
  std::ifstream f(kTruth);
  EXPECT_TRUE(f.good()) << "cannot read " << kTruth;
  return Json::parse(f);
}

void expect_frame_object(const Json& f, bool with_landmarks) {
  const std::vector<std::string> expected_keys =
      with_landmarks
          ? std::vector<std::string>{"event",    "timestamp_us", "sequence", "state", "found",
                                     "detected", "box",          "yaw",      "pitch", "roll",
                                     "smoothed", "fit_quality",  "landmarks"}
          : std::vector<std::string>{"event", "timestamp_us", "sequence", "state",
                                     "found", "detected",     "box",      "yaw",
                                     "pitch", "roll",         "smoothed", "fit_quality"};
  ASSERT_EQ(keys(f), expected_keys) << f.dump();
  EXPECT_TRUE(f["state"] == "tracking" || f["state"] == "searching") << f["state"];
  EXPECT_TRUE(f["detected"].is_boolean());
  ASSERT_EQ(f["box"].size(), 4u);
  const double x = f["box"][0], y = f["box"][1], w = f["box"][2], h = f["box"][3];
  EXPECT_GT(w, 50);
  EXPECT_GT(h, 50);
  EXPECT_TRUE(x + w > 0 && x < 640 && y + h > 0 && y < 480) << f["box"].dump();
  for (const char* a : {"yaw", "pitch", "roll"}) {
    ASSERT_TRUE(f[a].is_number()) << a;
    ASSERT_TRUE(f["smoothed"][a].is_number()) << a;
  }
  EXPECT_GE(f["fit_quality"].get<double>(), 0);
  EXPECT_LE(f["fit_quality"].get<double>(), 1);
  if (!with_landmarks) return;
  ASSERT_EQ(f["landmarks"].size(), 68u);
  for (const Json& p : f["landmarks"]) {
    ASSERT_EQ(p.size(), 2u);
    EXPECT_TRUE(p[0].is_number() && p[1].is_number());
  }
}

// Mean distance of the printed points from the clip's exact landmark projections.
double mean_point_error(const Json& printed, const Json& exact) {
  double e = 0;
  for (size_t i = 0; i < 68; ++i)
    e += std::hypot(printed[i][0].get<double>() - exact[i][0].get<double>(),
                    printed[i][1].get<double>() - exact[i][1].get<double>());
  return e / 68;
}

TEST_F(TrackCli, JsonLinesFollowTheWholeSampleWithLandmarksAndSlotEvents) {
  const Json truth = sample_truth();
  const Json& true_frames = truth["frames"];
  ASSERT_GT(true_frames.size(), 100u);

  const CliResult r = run(shell_quoted(kSampleUri) + " --json-lines --landmarks");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::vector<Json> lines = json_lines(r.out);
  const std::vector<Json> frames = events_of(lines, "frame");
  const std::vector<Json> slots = events_of(lines, "slot");
  EXPECT_EQ(frames.size() + slots.size(), lines.size()) << "only frame and slot events";
  ASSERT_EQ(frames.size(), true_frames.size()) << "one object per frame of the file";

  double yaw_error = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Json& f = frames[i];
    EXPECT_EQ(f["sequence"].get<uint64_t>(), i);
    // The file source derives timestamps from the container's frame times (truncated to
    // microseconds, where the generator rounded).
    EXPECT_NEAR(f["timestamp_us"].get<double>(), true_frames[i]["timestamp_us"].get<double>(), 1.0);
    if (i > 0) {
      EXPECT_GT(f["timestamp_us"].get<int64_t>(), frames[i - 1]["timestamp_us"].get<int64_t>());
    }
    ASSERT_TRUE(f["found"].get<bool>()) << "the sample's face is visible in every frame";
    EXPECT_EQ(f["state"], "tracking");
    expect_frame_object(f, true);
    yaw_error += std::abs(f["yaw"].get<double>() - true_frames[i]["yaw"].get<double>());
    // dlib on the untextured render is a few pixels off (tests/core/tracking measure 5-8 px
    // when turned); a face 180 px tall.
    EXPECT_LT(mean_point_error(f["landmarks"], true_frames[i]["landmarks"]), 15.0);
  }
  // The numbers are the tracker's, not placeholders: close to the clip's true yaw.
  EXPECT_LT(yaw_error / frames.size(), 3.0);
  EXPECT_TRUE(frames.front()["detected"].get<bool>()) << "the first frame needs the detector";

  // Slot events: each follows the frame that caused it, within the slot's tolerance.
  const std::map<std::string, double> target = {{"frontal", 0}, {"left", -30}, {"right", 30}};
  std::map<std::string, int> per_slot;
  uint64_t last_frame = 0;
  for (const Json& j : lines) {
    if (j["event"] == "frame") {
      last_frame = j["sequence"];
      continue;
    }
    ASSERT_EQ(keys(j), (std::vector<std::string>{"event", "slot", "yaw", "score", "eyes", "mouth",
                                                 "sequence", "timestamp_us"}));
    // The sample's subject keeps the eyes open and the mouth closed throughout.
    EXPECT_GT(j["eyes"].get<double>(), 0.9);
    EXPECT_GT(j["mouth"].get<double>(), 0.9);
    const std::string slot = j["slot"];
    ASSERT_TRUE(target.count(slot)) << slot;
    ++per_slot[slot];
    EXPECT_EQ(j["sequence"].get<uint64_t>(), last_frame) << "after its own frame";
    EXPECT_EQ(j["timestamp_us"].get<int64_t>(), frames[last_frame]["timestamp_us"].get<int64_t>());
    EXPECT_NEAR(j["yaw"].get<double>(), frames[last_frame]["yaw"].get<double>(), 0.01);
    EXPECT_NEAR(j["yaw"].get<double>(), target.at(slot), 8.0) << slot;
    EXPECT_GT(j["score"].get<double>(), 0);
    EXPECT_LE(j["score"].get<double>(), 1);
  }
  for (const auto& [slot, yaw] : target) EXPECT_GE(per_slot[slot], 1) << "no event for " << slot;
}

TEST_F(TrackCli, FramesStopsAfterNAndLandmarksOnlyWhenAsked) {
  const CliResult r = run(shell_quoted(kSampleUri) + " --json-lines --frames 7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Json> frames = events_of(json_lines(r.out), "frame");
  ASSERT_EQ(frames.size(), 7u);
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i]["sequence"].get<uint64_t>(), i);
    expect_frame_object(frames[i], false);
  }
}

TEST_F(TrackCli, ReadableOutputWithoutJsonLines) {
  const CliResult r = run(shell_quoted(kSampleUri) + " --frames 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("source: ", 0), 0u) << r.out;
  for (const char* line : {"\n#0 ", "\n#1 ", "\n#2 "})
    EXPECT_NE(r.out.find(line), std::string::npos) << line;
  EXPECT_EQ(r.out.find("\n#3 "), std::string::npos) << "stopped after 3 frames";
  EXPECT_NE(r.out.find("3 frames, detector ran on 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("best frontal #"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("best left    none"), std::string::npos) << r.out;
}

TEST_F(TrackCli, MissingFileIsAClearError) {
  const std::string missing = (dir_ / "no_such_clip.avi").string();
  const CliResult r = run(shell_quoted("file:" + missing + "?realtime=0") + " --json-lines");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.out, "") << "no JSON for a source that cannot be opened";
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST_F(TrackCli, BadUriIsAClearError) {
  {
    const CliResult r = run("'bogus://camera' --json-lines");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("unknown scheme 'bogus'"), std::string::npos) << r.err;
  }
  {
    const CliResult r = run(shell_quoted("file:" + kSample + "?realtime=maybe"));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("realtime must be 0 or 1"), std::string::npos) << r.err;
  }
  {
    const CliResult r = run(shell_quoted(kSampleUri) + " --frames 0");
    EXPECT_NE(r.exit_code, 0) << "--frames must be positive";
    EXPECT_NE(r.err.find("--frames"), std::string::npos) << r.err;
  }
}

}  // namespace
