// `headcast db build` off a terminal (a pipe, a log file): plain progress lines, never a
// carriage-return bar.
#include <gtest/gtest.h>

#include "tests/client/cli_runner.h"

namespace headcast::testing {
namespace {

TEST(DbBuildCli, ProgressOffATerminalIsPlainLines) {
  const std::filesystem::path dir = make_test_dir("db_build_progress");
  const std::string out = (dir / "three.hcdb").string();
  const CliResult r =
      run_headcast("db build --count 3 -o " + shell_quoted(out), (dir / "err").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("\033["), std::string::npos) << "no terminal escapes: " << r.err;
  EXPECT_NE(r.err.find("rendered 3/3 heads\n"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("wrote " + out + ": 3 heads"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace headcast::testing
