// `headcast landmarks` as a user runs it: exact JSON shape, exit codes, and the messages
// for bad files. The face photo is dlib's example 2008_002470.jpg (see
// tests/core/landmarks/landmark_detector_test.cpp for why it is not in the repository).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/client/cli_runner.h"

namespace {

const std::string kFacePhoto = "/usr/share/doc/libdlib19.1/examples/faces/2008_002470.jpg";
using headcast::testing::CliResult;
using Result = CliResult;
using headcast::testing::shell_quoted;
inline std::string quoted(const std::string& s) { return shell_quoted(s); }

class LandmarksCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = headcast::testing::make_test_dir("headcast_landmarks_cli");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  Result run(const std::string& args) const {
    return headcast::testing::run_headcast("landmarks " + args, path("stderr.txt"));
  }

  // A photo with faces, or a failure that says where it was looked for.
  bool have_face_photo() const {
    if (std::filesystem::exists(kFacePhoto)) return true;
    ADD_FAILURE() << "test photo missing: " << kFacePhoto
                  << " (installed by libdlib19.1, a dependency of libdlib-dev)";
    return false;
  }

  std::string no_face_image() const {
    const std::string p = path("plain.png");
    cv::imwrite(p, cv::Mat(240, 320, CV_8UC3, cv::Scalar(30, 140, 220)));
    return p;
  }

  std::filesystem::path dir_;
};

std::vector<std::string> keys(const nlohmann::ordered_json& j) {
  std::vector<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.push_back(it.key());
  return k;
}

int count_lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

TEST_F(LandmarksCli, JsonHasExactlyTheDocumentedShape) {
  if (!have_face_photo()) return;
  const Result r = run("--json " + quoted(kFacePhoto));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(count_lines(r.out), 1) << "JSON on one line";
  const auto j = nlohmann::ordered_json::parse(r.out);
  ASSERT_EQ(keys(j), std::vector<std::string>{"images"});
  ASSERT_EQ(j["images"].size(), 1u);
  const auto& image = j["images"][0];
  EXPECT_EQ(keys(image), (std::vector<std::string>{"image", "faces"}));
  EXPECT_EQ(image["image"], kFacePhoto);
  ASSERT_EQ(image["faces"].size(), 6u);
  double last_area = 1e18;
  for (const auto& face : image["faces"]) {
    EXPECT_EQ(keys(face), (std::vector<std::string>{"box", "landmarks", "yaw", "pitch", "roll", "confidence"}));
    ASSERT_EQ(face["box"].size(), 4u);
    for (const auto& v : face["box"]) EXPECT_TRUE(v.is_number());
    const double area = face["box"][2].get<double>() * face["box"][3].get<double>();
    EXPECT_LE(area, last_area) << "largest first";
    last_area = area;
    ASSERT_EQ(face["landmarks"].size(), 68u);
    for (const auto& p : face["landmarks"]) {
      ASSERT_EQ(p.size(), 2u);
      EXPECT_TRUE(p[0].is_number() && p[1].is_number());
    }
    for (const char* angle : {"yaw", "pitch", "roll"}) {
      ASSERT_TRUE(face[angle].is_number()) << angle;
      EXPECT_LT(std::abs(face[angle].get<double>()), 90) << angle;
    }
  }
}

TEST_F(LandmarksCli, TextSummaryByDefault) {
  if (!have_face_photo()) return;
  const Result r = run(quoted(kFacePhoto));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(kFacePhoto + ": 6 faces"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("face 1: box "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("yaw "), std::string::npos) << r.out;
}

// Issue 17: "no face" is an error (README: non-zero exit); the JSON is still complete.
TEST_F(LandmarksCli, NoFaceGivesAnEmptyListAndAnErrorExit) {
  const std::string img = no_face_image();
  const Result r = run("--json " + quoted(img));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out);
  EXPECT_EQ(j["images"][0]["faces"], nlohmann::ordered_json::array());
  EXPECT_EQ(r.out, "{\"images\":[{\"image\":\"" + img + "\",\"faces\":[]}]}\n");
  EXPECT_NE(r.err.find("error: no face found in"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(img), std::string::npos) << r.err;
}

TEST_F(LandmarksCli, ABadFileIsOneLineNamingItAndExitsNonZero) {
  for (const std::string& bad : {path("missing.jpg"), path("notes.txt")}) {
    std::ofstream(path("notes.txt")) << "not an image\n";
    const Result r = run("--json " + quoted(bad));
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  }
}

// Issue 17: JSON is complete or absent: with an unreadable image there is none (never a
// document that silently lacks an image); the text output still shows the readable ones.
TEST_F(LandmarksCli, SeveralImagesReportEachBadOneAndPrintNoPartialJson) {
  const std::string good = no_face_image();
  std::ofstream(path("notes.txt")) << "not an image\n";
  const Result r = run("--json " + quoted(path("missing.jpg")) + " " + quoted(good) + " " +
                       quoted(path("notes.txt")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "") << "no partial JSON";
  EXPECT_NE(r.err.find("missing.jpg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("notes.txt"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 3) << "two errors and the no-face error:\n" << r.err;
  const Result text = run(quoted(path("missing.jpg")) + " " + quoted(kFacePhoto));
  EXPECT_EQ(text.exit_code, 1);
  EXPECT_NE(text.out.find(kFacePhoto + ": 6 faces"), std::string::npos) << text.out;
}

TEST_F(LandmarksCli, AMissingModelIsAClearError) {
  const Result r = run("--model " + quoted(path("nope.dat")) + " " + quoted(no_face_image()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("landmark model not found"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nope.dat"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(LandmarksCli, NeedsAnImage) {
  const Result r = run("");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("images"), std::string::npos) << r.err;
}

}  // namespace
