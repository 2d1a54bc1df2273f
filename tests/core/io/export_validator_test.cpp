// The Khronos glTF-Validator (tools/gltf_validator, installed by scripts/setup.sh) must
// report zero errors on our GLBs, and the default head must stay under 10 MB with a
// 2048x2048 JPEG texture. The validator is part of the test set-up, so a missing node or
// package is a failure, not a skip.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/binary_io.h"
#include "core/io/glb_writer.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

// A skin-coloured 2048x2048 JPEG with pore-scale noise, so that it compresses like a real
// face texture (~1.5 MB at quality 90) rather than like a flat colour (a few kB).
const std::vector<uint8_t>& jpeg_2048() {
  static const std::vector<uint8_t> bytes = [] {
    cv::Mat img(2048, 2048, CV_8UC3, cv::Scalar(120, 150, 205));  // BGR
    cv::Mat noise(img.size(), CV_8SC3);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, 0, 12);
    cv::add(img, noise, img, cv::noArray(), CV_8UC3);
    std::vector<uint8_t> out;
    cv::imencode(".jpg", img, out, {cv::IMWRITE_JPEG_QUALITY, 90});
    return out;
  }();
  return bytes;
}

ExportMesh textured_head(bool morph_targets) {
  ExportOptions o;
  o.include_morph_targets = morph_targets;
  ExportMesh m = build_export_mesh(model(), model().neutral(), o);
  attach_texture(m, "skin", {"image/jpeg", jpeg_2048()});
  return m;
}

class ExportValidator : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("headcast_export_validator_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes the GLB, runs validate.js on it and returns the report; fails the test with
  // the validator's messages if it reports any error.
  nlohmann::json validate(const ExportMesh& mesh, const std::string& name) {
    const std::string src = HEADCAST_TEST_SOURCE_DIR;
    const std::string script = src + "/tools/gltf_validator/validate.js";
    const bool have_node = std::system("node --version > /dev/null 2>&1") == 0;
    const bool have_package =
        fs::exists(src + "/tools/gltf_validator/node_modules/gltf-validator/package.json");
    if (!have_node || !have_package) {
      ADD_FAILURE() << (have_node ? "the gltf-validator npm package is not installed"
                                  : "node is not installed")
                    << ": run scripts/setup.sh (it runs npm ci in tools/gltf_validator)";
      return {};
    }
    const fs::path glb = dir_ / (name + ".glb"), err = dir_ / (name + ".stderr");
    write_glb(glb.string(), mesh);
    const std::string cmd =
        "node '" + script + "' '" + glb.string() + "' 2> '" + err.string() + "'";
    std::string out;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) {
      ADD_FAILURE() << "cannot run: " << cmd;
      return {};
    }
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
    const int status = pclose(pipe);
    const auto report = nlohmann::json::parse(out, nullptr, /*allow_exceptions=*/false);
    if (report.is_discarded() || !report.contains("issues")) {
      const auto e = read_file_bytes(err.string());
      ADD_FAILURE() << "validate.js gave no report (status " << status << "): "
                    << std::string(e.begin(), e.end());
      return {};
    }
    const auto& issues = report["issues"];
    std::cout << "[ export   ] " << name << ".glb: " << fs::file_size(glb) << " bytes, "
              << issues["numErrors"] << " errors, " << issues["numWarnings"] << " warnings, "
              << issues["numInfos"] << " infos, " << issues["numHints"] << " hints\n";
    for (const auto& m : issues["messages"])
      if (m["severity"].get<int>() <= 1)  // 0 error, 1 warning
        std::cout << "    " << (m["severity"] == 0 ? "error " : "warning ") << m["code"] << " "
                  << m.value("pointer", std::string()) << ": " << m["message"] << "\n";
    EXPECT_EQ(issues["numErrors"], 0) << out;
    EXPECT_EQ(status, 0);
    return report;
  }

  fs::path dir_;
};

TEST_F(ExportValidator, PlainNeutralHeadHasNoErrors) {
  ExportOptions o;
  o.include_morph_targets = false;
  validate(build_export_mesh(model(), model().neutral(), o), "plain");
}

TEST_F(ExportValidator, TexturedHeadWith53MorphTargetsHasNoErrors) {
  const auto report = validate(textured_head(true), "textured_morphs");
  if (report.is_null()) return;
  const auto& info = report["info"];
  EXPECT_EQ(info["hasMorphTargets"], true) << info.dump();
  EXPECT_EQ(info["totalVertexCount"], 28151) << info.dump();
  ASSERT_EQ(info["resources"].size(), 2u) << info.dump();  // the BIN chunk and the JPEG
  EXPECT_EQ(info["resources"][1]["mimeType"], "image/jpeg");
  EXPECT_EQ(info["resources"][1]["image"]["width"], 2048);
}

TEST_F(ExportValidator, StrandEyelashesWithAMaskMaterialHaveNoErrors) {
  ExportMesh m = textured_head(true);
  attach_eyelash_strands(m, model());
  const auto report = validate(m, "eyelash_strands");
  if (report.is_null()) return;
  const auto& resources = report["info"]["resources"];
  ASSERT_EQ(resources.size(), 3u) << resources.dump();  // BIN, the skin JPEG, the lash PNG
  EXPECT_EQ(resources[2]["mimeType"], "image/png");
  EXPECT_EQ(resources[2]["image"]["width"], 512);
  EXPECT_EQ(resources[2]["image"]["format"], "rgba") << resources[2].dump();
}

TEST_F(ExportValidator, AllSeventeenPartsWithBlendedLayersHaveNoErrors) {
  ExportOptions o;
  for (int g = 0; g < kGeometryCount; ++g) o.parts.push_back(g);
  validate(build_export_mesh(model(), model().shape({1.5f, -1.0f}, {}), o), "all_parts");
}

TEST(ExportSize, DefaultHeadWithA2048JpegIsUnder10MBAndTheAvatarUnder8MB) {
  ASSERT_GT(jpeg_2048().size(), 1000000u) << "the test texture should weigh like a real one";
  ExportOptions plain;
  plain.include_morph_targets = false;
  const size_t bare = encode_glb(build_export_mesh(model(), model().neutral(), plain)).size();
  const size_t morphs = encode_glb(build_export_mesh(model(), model().neutral())).size();
  const size_t textured = encode_glb(textured_head(false)).size();
  const size_t full = encode_glb(textured_head(true)).size();
  std::cout << "[ export   ] GLB bytes: mesh only " << bare << ", + 53 morph targets " << morphs
            << ", + 2048 JPEG (" << jpeg_2048().size() << ") " << textured << ", both " << full
            << "\n";
  EXPECT_LT(full, 10u * 1000 * 1000);
  // Issue 11's budget: the finished avatar (53 targets, 2048 skin texture, eyelash strands)
  // at most 8 MB.
  ExportMesh avatar = textured_head(true);
  attach_eyelash_strands(avatar, model());
  const size_t with_lashes = encode_glb(avatar).size();
  std::cout << "[ export   ] + eyelash strands " << with_lashes << "\n";
  EXPECT_LE(with_lashes, 8u * 1000 * 1000);
}

}  // namespace
}  // namespace headcast
