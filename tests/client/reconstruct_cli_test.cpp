// `headcast reconstruct` and `headcast db build` as a user runs them: the bundled sample
// becomes a valid GLB whose extras carry the 68 landmarks, and each kind of bad input
// gets a one-line error naming the problem and a non-zero exit code.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include "core/database/head_database.h"
#include "core/io/mesh_export.h"
#include "core/model/face_model.h"
#include "tests/client/cli_runner.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::shell_quoted;

const std::string kSample = HEADCAST_TEST_DATA_DIR "/samples/frontal.jpg";
const std::string& kDb = testing::kTestDb;

class ReconstructCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_test_dir("headcast_reconstruct_cli");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  CliResult reconstruct(const std::string& image, const std::string& extra = "", const std::string& db = kDb) const {
    return testing::run_headcast("reconstruct --frontal " + shell_quoted(image) + " -o " + shell_quoted(path("out.glb")) +
                                     " --db " + shell_quoted(db) + " --build-db " + extra,
                                 path("stderr.txt"));
  }
  static int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }
  fs::path dir_;
};

using testing::glb_json;

TEST_F(ReconstructCli, TheSamplePhotoBecomesAGlbWithTheLandmarkExtras) {
  const CliResult r = reconstruct(kSample, "--obj " + shell_quoted(path("out.obj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
  const nlohmann::json j = glb_json(path("out.glb"));
  const auto& lm = j["nodes"][0]["extras"]["headcast"]["landmarks68"];
  ASSERT_EQ(lm.size(), 68u);
  for (const auto& p : lm) ASSERT_EQ(p.size(), 3u);
  // The nose tip (landmark 31) is in front of the eye corners, in metres.
  EXPECT_GT(lm[30][2].get<double>(), lm[36][2].get<double>());
  EXPECT_LT(std::abs(lm[30][0].get<double>()), 0.01);
  EXPECT_EQ(j["meshes"][0]["extras"]["targetNames"].size(), 53u);
  EXPECT_TRUE(fs::exists(path("out.obj")));
  EXPECT_TRUE(fs::exists(path("out.mtl")));
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos);
}

// The face error of an OBJ that `reconstruct` wrote against the head behind
// data/samples/frontal.jpg: tools/make_sample renders sample_database_heads(model, 1,
// 4242)[0], an identity that is not in the database. Mean distance in mm over the ICT
// narrow face area (vertices 0-6705) after a rigid alignment of that area (Umeyama,
// no scale): a single photo does not fix where the head sits, only its shape. -1 if the
// OBJ does not have the ICT vertex layout.
double sample_face_error_mm(const std::string& obj_path) {
  static const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  static const std::vector<float> truth = sample_database_heads(model, 1, 4242)[0].vertices;  // cm
  // The OBJ writer welds export vertices back to model vertices, in order of first use.
  static const std::vector<int> obj_vertex_model = [] {
    const ExportMesh m = build_export_mesh(model, model.neutral());
    std::vector<int> order;
    std::vector<bool> seen(model.num_vertices(), false);
    for (int v : m.export_to_model_vertex)
      if (!seen[v]) seen[v] = true, order.push_back(v);
    return order;
  }();
  constexpr int kFace = 6706;
  Eigen::Matrix3Xd got(3, kFace), want(3, kFace);
  std::ifstream in(obj_path);
  size_t j = 0;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    if (j >= obj_vertex_model.size()) return -1;
    const int v = obj_vertex_model[j++];
    double x, y, z;
    if (std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z) != 3) return -1;
    if (v >= kFace) continue;
    got.col(v) = Eigen::Vector3d(x, y, z) * 1000.0;  // m -> mm
    want.col(v) = Eigen::Vector3d(truth[3 * v], truth[3 * v + 1], truth[3 * v + 2]) * 10.0;  // cm -> mm
    ++n;
  }
  if (j != obj_vertex_model.size() || n != kFace) return -1;
  const Eigen::Matrix4d t = Eigen::umeyama(got, want, false);
  const Eigen::Matrix3Xd aligned = (t.topLeftCorner<3, 3>() * got).colwise() + t.topRightCorner<3, 1>();
  return (aligned - want).colwise().norm().mean();
}

// Accuracy, not only structure: the sample's head against its known truth. Measured
// 2026-12-17 (deterministic): robust-fit 4.128 mm, the database's mean head 3.620 mm. From
// ONE frontal photo the default is not better than the mean head here (depth is the
// prior's; the evaluation's gain needs the ±30 degree views), so the test pins both: the
// default within 4.4 mm of the truth (a broken frame, scale or vertex order gives
// centimetres), and the mean head at its reference value, so that the metric, the
// database and the sample stay what the numbers say.
TEST_F(ReconstructCli, TheSamplesShapeIsCloseToItsKnownHead) {
  const CliResult r = reconstruct(kSample, "--no-texture --obj " + shell_quoted(path("out.obj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double robust = sample_face_error_mm(path("out.obj"));
  const CliResult m = reconstruct(kSample, "--no-texture --method mean --obj " + shell_quoted(path("out.obj")));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const double mean = sample_face_error_mm(path("out.obj"));
  std::printf("[ accuracy ] frontal.jpg face error after rigid alignment: robust-fit %.3f mm, mean head %.3f mm\n",
              robust, mean);
  ASSERT_GT(robust, 0) << "the OBJ does not have the ICT vertex layout";
  EXPECT_LT(robust, 4.4);
  EXPECT_NEAR(mean, 3.620, 0.02);
}

TEST_F(ReconstructCli, EveryShapeMethodWritesItsOwnHeadAndUnknownOnesAreRejected) {
  std::vector<nlohmann::json> landmarks;
  for (const char* method : {"mean", "regions", "fit", "regions-fit", "robust-fit"}) {
    const CliResult r = reconstruct(kSample, std::string("--no-texture --method ") + method);
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.err;
    const std::string said = std::string("shape method: ") + method;
    const size_t at = r.out.find(said);
    ASSERT_NE(at, std::string::npos) << r.out;
    EXPECT_TRUE(r.out[at + said.size()] == '\n' || r.out[at + said.size()] == ' ') << r.out;  // not a prefix
    landmarks.push_back(glb_json(path("out.glb"))["nodes"][0]["extras"]["headcast"]["landmarks68"]);
  }
  for (size_t i = 0; i < landmarks.size(); ++i)
    for (size_t j = i + 1; j < landmarks.size(); ++j) EXPECT_NE(landmarks[i], landmarks[j]) << i << " vs " << j;
  // The default is robust-fit.
  const CliResult d = reconstruct(kSample, "--no-texture");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.out.find("shape method: robust-fit"), std::string::npos) << d.out;
  const CliResult bad = reconstruct(kSample, "--method best");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--method"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("regions-fit"), std::string::npos) << bad.err;
}

TEST_F(ReconstructCli, MissingAndNonImageFilesAreOneLineErrors) {
  CliResult r = reconstruct(path("nope.jpg"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("nope.jpg"), std::string::npos) << r.err;
  std::ofstream(path("text.jpg")) << "this is not an image\n";
  r = reconstruct(path("text.jpg"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("text.jpg"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out.glb")));
}

TEST_F(ReconstructCli, NoFaceAndATooSmallFaceAreOneLineErrors) {
  cv::imwrite(path("wall.png"), cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 90)));
  CliResult r = reconstruct(path("wall.png"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no face found"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  r = reconstruct(kSample, "--min-face 1000");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("too small"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out.glb")));
}

TEST_F(ReconstructCli, SeveralFacesUseTheLargestAndSaySo) {
  const cv::Mat face = cv::imread(kSample);
  ASSERT_FALSE(face.empty());
  cv::Mat small;
  cv::resize(face, small, {}, 0.75, 0.75, cv::INTER_AREA);
  cv::Mat both(face.rows, face.cols + small.cols, CV_8UC3, cv::Scalar(120, 110, 90));
  face.copyTo(both(cv::Rect(0, 0, face.cols, face.rows)));
  small.copyTo(both(cv::Rect(face.cols, 0, small.cols, small.rows)));
  cv::imwrite(path("two.png"), both);
  const CliResult r = reconstruct(path("two.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 faces"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("using the largest"), std::string::npos) << r.err;
}

TEST_F(ReconstructCli, CorruptOrForeignDatabaseCachesAreOneLineErrors) {
  std::ofstream(path("bad.hcdb")) << "not a database";
  // regions matches against the database (the default robust-fit does not load it).
  CliResult r = reconstruct(kSample, "--method regions", path("bad.hcdb"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("not a headcast database"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // A real cache cut short.
  ASSERT_EQ(reconstruct(kSample, "--method regions").exit_code, 0);  // makes sure kDb exists
  std::ifstream in(kDb, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(path("cut.hcdb"), std::ios::binary).write(bytes.data(), bytes.size() / 2);
  r = reconstruct(kSample, "--method regions", path("cut.hcdb"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("corrupt"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

// Issue 17, finding 6: a --db that is not there is a typo, as in the daemon: an error that
// says how to build one, and nothing written at that path.
TEST_F(ReconstructCli, AMistypedDatabasePathIsAnErrorNotANewDatabase) {
  const std::string typo = path("caches/heads-271.hcdb");
  const CliResult r = testing::run_headcast("reconstruct --frontal " + shell_quoted(kSample) + " -o " +
                                                shell_quoted(path("out.glb")) + " --method regions --db " +
                                                shell_quoted(typo),
                                            path("stderr.txt"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("--db '" + typo + "' does not exist"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("headcast db build -o " + typo), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--build-db"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(typo)) << "a database was built at the mistyped path";
  EXPECT_FALSE(fs::exists(path("out.glb")));
}

TEST_F(ReconstructCli, DbBuildWritesACacheThatReconstructLoads) {
  const CliResult b = testing::run_headcast("db build --count 8 -o " + shell_quoted(path("small.hcdb")), path("stderr.txt"));
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("8 heads"), std::string::npos) << b.out;
  const CliResult r = reconstruct(kSample, "--method regions", path("small.hcdb"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("ict-00"), std::string::npos) << r.out;
  // The default method needs no database: a missing one is neither built nor an error.
  const CliResult d = reconstruct(kSample, "--no-texture", path("never-built.hcdb"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_FALSE(fs::exists(path("never-built.hcdb")));
}

TEST_F(ReconstructCli, EverySubcommandHasHelp) {
  for (const char* cmd : {"reconstruct", "landmarks", "db build"}) {
    const CliResult r = testing::run_headcast(std::string(cmd) + " --help", path("stderr.txt"));
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd << ": " << r.out;
  }
}

}  // namespace
}  // namespace headcast
