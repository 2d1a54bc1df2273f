// `headcast track --give-up-after S` on a camera that never delivers: one clear error and
// exit 1 after S seconds, instead of retrying forever; FFmpeg's complaints meanwhile are
// our own lines, a few, not one per retry.
#include <gtest/gtest.h>

#include <sstream>

#include "tests/client/cli_runner.h"

namespace headcast::testing {
namespace {

TEST(TrackGiveUp, AnUnreachableCameraEndsWithAnErrorAfterTheGivenTime) {
  const std::filesystem::path dir = make_test_dir("track_give_up");
  // Port 9 on loopback: nothing listens, every connect is refused at once.
  const CliResult r =
      run_headcast("track http://127.0.0.1:9/video --give-up-after 2", (dir / "err").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("error: no frame from http://127.0.0.1:9/video for 2 s (--give-up-after)"),
            std::string::npos)
      << r.err;
  std::istringstream in(r.err);
  int ffmpeg = 0;
  for (std::string line; std::getline(in, line);) {
    EXPECT_EQ(line.rfind("headcast: ", 0), 0u) << "a line that is not ours: " << line;
    ffmpeg += line.rfind("headcast: ffmpeg: ", 0) == 0;
  }
  EXPECT_LE(ffmpeg, 4) << r.err;
}

}  // namespace
}  // namespace headcast::testing
