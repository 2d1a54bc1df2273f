// headcastd's flags and config keys come from one table: each key is its flag's name with
// '_' for '-', and an unknown key's error lists them all.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.h"
#include "core/tracking/face_tracker.h"
#include "service/daemon_config.h"

namespace headcast::service {
namespace {

TEST(DaemonOptions, ConfigKeysAreTheFlagNamesWithUnderscores) {
  // The documented flags (service/README.md), in --help order.
  const std::vector<std::string> flags = {"source",
                                          "listen",
                                          "method",
                                          "db",
                                          "build-db",
                                          "out-dir",
                                          "token-file",
                                          "tls-cert",
                                          "tls-key",
                                          "landmark-model",
                                          "landmarker",
                                          "focal",
                                          "gone-timeout",
                                          "give-up-after",
                                          "max-push-frame-bytes",
                                          "max-push-fps",
                                          "texture-size",
                                          "reconstruction-nice",
                                          "search-stride",
                                          "max-frame-pixels",
                                          "out-max-files",
                                          "out-max-bytes",
                                          "max-subscribers-per-peer",
                                          "max-get-avatar-per-peer",
                                          "max-push-streams-per-peer",
                                          "max-avatar-transfers",
                                          "reflection",
                                          "metrics",
                                          "http"};
  ASSERT_EQ(daemon_options().size(), flags.size());
  for (size_t i = 0; i < flags.size(); ++i) {
    EXPECT_EQ(daemon_options()[i].flag, flags[i]);
    std::string key = flags[i];
    std::replace(key.begin(), key.end(), '-', '_');
    EXPECT_EQ(config_key(daemon_options()[i]), key);
  }
}

TEST(DaemonOptions, EachKeySetsItsSetting) {
  const std::string path = ::testing::TempDir() + "/headcastd_keys.json";
  std::ofstream(path)
      << R"({"gone_timeout": 4.5, "give_up_after": 30, "build_db": true, "out_dir": "/srv/a",
                            "max_push_frame_bytes": 1000, "texture_size": 0, "tls_cert": "c.pem", "focal": 912.5})";
  DaemonConfig c;
  c.merge_json_file(path);
  EXPECT_EQ(c.gone_timeout_s, 4.5);
  EXPECT_EQ(c.give_up_after_s, 30);
  EXPECT_TRUE(c.build_db);
  EXPECT_EQ(c.out_dir, "/srv/a");
  EXPECT_EQ(c.max_push_frame_bytes, 1000u);
  EXPECT_EQ(c.texture_size, 0);
  EXPECT_EQ(c.tls_cert, "c.pem");
  EXPECT_EQ(c.focal_px, 912.5);
}

TEST(DaemonOptions, AnUnknownKeyListsTheValidOnes) {
  const std::string path = ::testing::TempDir() + "/headcastd_typo.json";
  std::ofstream(path) << R"({"outdir": "/srv/a"})";
  DaemonConfig c;
  try {
    c.merge_json_file(path);
    FAIL() << "an unknown key must be an error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown key 'outdir'"), std::string::npos) << m;
    for (const DaemonOption& o : daemon_options())
      EXPECT_NE(m.find(config_key(o)), std::string::npos) << config_key(o) << " missing in: " << m;
  }
}

// fuzz_config found the first: nlohmann casts 1.7e41 into a uint64_t, which is undefined.
TEST(DaemonOptions, AWholeNumberKeyRefusesFloatsNegativesAndOverflow) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"max_frame_pixels": 167544666666666666666666666666666666666666})", "whole number"},
      {R"({"texture_size": 512.5})", "whole number"},
      {R"({"texture_size": 3000000000})", "too large (at most 2147483647)"},
      {R"({"texture_size": -3000000000})", "too small (at least -2147483648)"},
      {R"({"out_max_files": -1})", "must not be negative"},
      {R"({"max_push_frame_bytes": "1000"})", "whole number"},
  };
  for (const auto& [json, expected] : cases) {
    const std::string path = ::testing::TempDir() + "/headcastd_numbers.json";
    std::ofstream(path) << json;
    DaemonConfig c;
    try {
      c.merge_json_file(path);
      ADD_FAILURE() << json << " must be refused";
    } catch (const Error& e) {
      const std::string m = e.what();
      const std::string key = json.substr(2, json.find('"', 2) - 2);
      EXPECT_NE(m.find("'" + key + "'"), std::string::npos) << m;
      EXPECT_NE(m.find(expected), std::string::npos) << m;
    }
  }
  const std::string path = ::testing::TempDir() + "/headcastd_numbers_ok.json";
  std::ofstream(path) << R"({"max_frame_pixels": 18446744073709551615, "texture_size": -5})";
  DaemonConfig c;
  c.merge_json_file(path);  // in range: taken as it is; check() judges the value
  EXPECT_EQ(c.max_frame_pixels, std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(c.texture_size, -5);
}

TEST(DaemonOptions, AFocalLengthIsZeroOrPositive) {
  DaemonConfig c;
  EXPECT_EQ(c.focal_px, 0);  // the frame width
  c.focal_px = -640;
  EXPECT_THROW(c.check(), Error);
  c.focal_px = 640;
  EXPECT_NO_THROW(c.check());
}

TEST(DaemonOptions, ABadGiveUpAfterIsRefused) {
  DaemonConfig c;
  c.give_up_after_s = -1;
  EXPECT_THROW(c.check(), Error);
  c.give_up_after_s = 0;
  EXPECT_NO_THROW(c.check());
}

TEST(DaemonOptions, TheSearchStrideIsTheTrackersAndBounded) {
  DaemonConfig c;
  EXPECT_EQ(c.search_stride, TrackerParams{}.search_stride);
  c.search_stride = 1;  // every frame
  EXPECT_NO_THROW(c.check());
  c.search_stride = 0;
  EXPECT_THROW(c.check(), Error);
  c.search_stride = 31;
  EXPECT_THROW(c.check(), Error);
}

}  // namespace
}  // namespace headcast::service
