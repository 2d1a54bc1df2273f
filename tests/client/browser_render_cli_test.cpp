// The bundled sample's avatar in a browser, as a web or VR client sees it:
// tools/render_glb/render_sheet.js loads the GLB with three.js in headless Chromium
// (SwiftShader WebGL) and renders front, +-30 and +-60 degrees. Chromium and web/'s npm
// packages are part of the set-up (scripts/setup.sh), so their absence is a failure that
// says what to run, like the glTF validator's.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "tests/client/cli_runner.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;
using testing::shell_quoted;

const std::string kSource = HEADCAST_TEST_SOURCE_DIR;
const std::string kSamples = std::string(HEADCAST_TEST_DATA_DIR) + "/samples";

std::string run_capture(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int s = pclose(p);
  status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

TEST(BrowserRender, BundledSampleLoadsWith53MorphTargetsJawOpenMovesTheMouthLashesAreStrands) {
  const std::string chromium =
      std::getenv("CHROMIUM") ? std::getenv("CHROMIUM") : "/usr/bin/chromium";
  ASSERT_TRUE(fs::exists(chromium)) << chromium << " is missing: run scripts/setup.sh";
  ASSERT_TRUE(fs::exists(kSource + "/web/node_modules/puppeteer-core/package.json") &&
              fs::exists(kSource + "/web/node_modules/three/package.json"))
      << "web/node_modules is missing: run scripts/setup.sh (npm ci --prefix web)";
  const fs::path dir = testing::make_test_dir("browser_render");
  const std::string glb = (dir / "sample.glb").string(), sheet = (dir / "sheet.png").string();
  const testing::CliResult r =
      testing::run_headcast("reconstruct --frontal " + shell_quoted(kSamples + "/frontal.jpg") +
                                " --left " + shell_quoted(kSamples + "/left.jpg") + " --right " +
                                shell_quoted(kSamples + "/right.jpg") + " -o " + shell_quoted(glb),
                            (dir / "reconstruct.err").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  int status = -1;
  const std::string out =
      run_capture("node " + shell_quoted(kSource + "/tools/render_glb/render_sheet.js") + " " +
                      shell_quoted(glb) + " --out " + shell_quoted(sheet) + " --check 2> " +
                      shell_quoted((dir / "render.err").string()),
                  status);
  const auto report = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << "no JSON report (status " << status << "): " << out;
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump(1);
  EXPECT_EQ(report["morphTargets"], 53);
  // The eyelashes arrive as a cut-out (alphaMode MASK -> alphaTest 0.5), not blended.
  bool lashes = false;
  for (const auto& m : report["materials"])
    if (m["name"] == "eyelashes") {
      lashes = true;
      EXPECT_DOUBLE_EQ(m["alphaTest"].get<double>(), 0.5);
      EXPECT_EQ(m["textured"], true);
    }
  EXPECT_TRUE(lashes);
  const auto& c = report["checks"];
  // jawOpen = 1 opens the mouth (most of its landmark box changes) and leaves the brows.
  EXPECT_GT(c["mouthChanged"].get<double>(), 0.3) << c.dump();
  EXPECT_LT(c["browChanged"].get<double>(), 0.02) << c.dump();
  // Drawn without their alpha the cards cover a good part of the eye region (~23 %
  // measured); as loaded only the strands show, and the rest of the card is transparent.
  EXPECT_GT(c["lashOpaque"].get<double>(), 0.1) << c.dump();
  EXPECT_LT(c["lashMask"].get<double>(), 0.4 * c["lashOpaque"].get<double>()) << c.dump();
  const cv::Mat png = cv::imread(sheet);
  EXPECT_EQ(png.size(), cv::Size(5 * 320, 400));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace headcast
