// headcastd's start-up checks, on the real binary: every mistake a newcomer makes at the
// command line ends the start with one clear line and exit code 1, before anything is lost.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/e2e/daemon_process.h"
#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string sample_source() { return "file:" + head_turn_clip() + "?realtime=1&loop=1"; }

// Every line headcastd writes on stderr is its own: "2026-...Z headcastd LEVEL: ..." or the
// one-line start-up error; no raw gRPC ("E1217 ...") or FFmpeg ("[tcp @ 0x...]") lines.
void expect_only_our_log_lines(const std::string& err) {
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);) {
    const bool ours = line.rfind("headcastd: error: ", 0) == 0 ||
                      (line.size() > 25 && line[4] == '-' && line[10] == 'T' && line[23] == 'Z' &&
                       line.compare(24, 11, " headcastd ") == 0);
    EXPECT_TRUE(ours) << "a line outside headcastd's log format: " << line;
  }
}

TEST(Startup, ASecondDaemonOnTheSamePortFailsWithAddressInUse) {
  DaemonProcess first(
      {"--source", sample_source(), "--listen", "127.0.0.1:0", "--texture-size", "0"}, "first");
  ASSERT_TRUE(first.wait_listening(60s)) << first.err();
  DaemonProcess second(
      {"--source", sample_source(), "--listen", first.address(), "--texture-size", "0"}, "second");
  EXPECT_EQ(second.wait_exit(60s), 1) << "the second daemon must not start:\n" << second.err();
  EXPECT_NE(second.err().find("address in use"), std::string::npos) << second.err();
  EXPECT_EQ(second.out().find("listening"), std::string::npos) << second.out();
  expect_only_our_log_lines(second.err());
  // The first one still serves.
  const CommandResult stats = run_headcast("stats " + first.address());
  EXPECT_EQ(stats.exit_code, 0) << stats.err;
  EXPECT_EQ(first.terminate(), 0) << first.err();
}

TEST(Startup, AnOutDirThatCannotBeWrittenIsRefused) {
  // A folder below a plain file can never be made (even by root, who ignores permissions).
  const std::string file = scratch_dir() + "/a_file";
  std::ofstream(file) << "not a folder";
  for (const std::string& dir : {file + "/avatars", file}) {
    DaemonProcess d({"--source", sample_source(), "--listen", "127.0.0.1:0", "--out-dir", dir});
    EXPECT_EQ(d.wait_exit(60s), 1) << d.err();
    EXPECT_NE(d.err().find("--out-dir '" + dir + "'"), std::string::npos) << d.err();
    EXPECT_EQ(d.out().find("listening"), std::string::npos);
  }
  if (geteuid() != 0) {  // permissions bind only non-root users
    const std::string ro = scratch_dir() + "/read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    DaemonProcess d({"--source", sample_source(), "--listen", "127.0.0.1:0", "--out-dir", ro});
    EXPECT_EQ(d.wait_exit(60s), 1) << d.err();
    EXPECT_NE(d.err().find("not writable"), std::string::npos) << d.err();
    fs::permissions(ro, fs::perms::owner_all);
  }
}

TEST(Startup, AMistypedDatabasePathIsAnErrorNotANewDatabase) {
  const std::string typo = scratch_dir() + "/caches/heads-271.hcdb";
  DaemonProcess d({"--source", sample_source(), "--listen", "127.0.0.1:0", "--method", "regions",
                   "--db", typo});
  EXPECT_EQ(d.wait_exit(60s), 1) << d.err();
  EXPECT_NE(d.err().find("--db '" + typo + "' does not exist"), std::string::npos) << d.err();
  EXPECT_NE(d.err().find("--build-db"), std::string::npos) << "says how to build it: " << d.err();
  EXPECT_FALSE(fs::exists(typo)) << "nothing was built at the mistyped path";
}

TEST(Startup, ConfigKeysAreTheFlagNamesAndAnUnknownKeyListsThem) {
  const std::string config = scratch_dir() + "/startup_config.json";
  std::ofstream(config) << R"({"gone_timout": 3})";
  DaemonProcess bad({"--config", config, "--listen", "127.0.0.1:0"});
  EXPECT_EQ(bad.wait_exit(60s), 1) << bad.err();
  const std::string err = bad.err();
  EXPECT_NE(err.find("unknown key 'gone_timout'"), std::string::npos) << err;
  for (const char* key :
       {"gone_timeout", "out_dir", "max_push_fps", "give_up_after", "build_db", "tls_cert"})
    EXPECT_NE(err.find(key), std::string::npos) << "the valid keys are listed: " << key << "\n"
                                                << err;
  // The key of --gone-timeout is gone_timeout; a bad value of it names the flag.
  std::ofstream(config) << R"({"gone_timeout": -1, "texture_size": 0})";
  DaemonProcess negative(
      {"--config", config, "--source", sample_source(), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(negative.wait_exit(60s), 1) << negative.err();
  EXPECT_NE(negative.err().find("--gone-timeout must be positive"), std::string::npos)
      << negative.err();
}

TEST(Startup, HelpShowsTheDefaults) {
  DaemonProcess help({"--help"});
  EXPECT_EQ(help.wait_exit(30s), 0);
  const std::string text = help.out();
  for (const char* shown :
       {"127.0.0.1:50051", "robust-fit", "--gone-timeout FLOAT=2", "2048", "--give-up-after"})
    EXPECT_NE(text.find(shown), std::string::npos) << shown << " in:\n" << text;
}

TEST(Startup, GivesUpOnACameraThatNeverDeliversWhenAsked) {
  // Port 9 (discard) on loopback: nothing listens, every connect is refused at once.
  DaemonProcess d(
      {"--source", "http://127.0.0.1:9/video", "--listen", "127.0.0.1:0", "--give-up-after", "2"});
  EXPECT_EQ(d.wait_exit(60s), 1) << d.err();
  const std::string err = d.err();
  EXPECT_NE(err.find("giving up on http://127.0.0.1:9/video"), std::string::npos) << err;
  // FFmpeg's complaints came through our log, rate-limited: a handful, not one per retry.
  size_t ffmpeg_lines = 0;
  for (size_t at = err.find("ffmpeg: "); at != std::string::npos; at = err.find("ffmpeg: ", at + 1))
    ++ffmpeg_lines;
  EXPECT_LE(ffmpeg_lines, 4u) << err;
  expect_only_our_log_lines(err);
}

}  // namespace
}  // namespace headcast::e2e
