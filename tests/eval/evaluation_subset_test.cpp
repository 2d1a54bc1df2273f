// docs/EVALUATION.md's evaluation on a small subset, in CI: on three in-model and three
// out-of-model (Surrey) test heads, seen in dlib-detected frontal and ±30 degree stills,
// the default shape method must stay better than the average head, on the median and the
// mean NoW-style error. (tools/method_eval runs the full table.)
#include <gtest/gtest.h>

#include <cstdio>

#include "core/database/database_cache.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "tools/eval/method_evaluation.h"
#include "tools/eval/surrey_model.h"

namespace headcast::eval {
namespace {

class EvaluationSubset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new FaceModel(FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict"));
    // The CLI tests' cache: built once per build tree.
    db_ = new HeadDatabase(
        load_or_build_database(*model_, HEADCAST_TEST_BINARY_DIR "/test-cache/heads-217.hcdb", true));
    detector_ = make_dlib_landmark_detector().release();
  }
  static void TearDownTestSuite() {
    delete detector_;
    delete db_;
    delete model_;
  }
  static void expect_default_beats_mean(const SetReport& r) {
    std::printf("%s\n", markdown_table(r).c_str());
    ASSERT_EQ(r.used, r.subjects) << "a frontal still without a detected face";
    ASSERT_EQ(r.methods.size(), 2u);
    const MethodReport& mean = r.methods[0];
    const MethodReport& best = r.methods[1];
    ASSERT_EQ(mean.method, ShapeMethod::kMean);
    ASSERT_EQ(best.method, kDefaultShapeMethod);
    EXPECT_GT(mean.median_mm, 0);
    EXPECT_LT(best.median_mm, mean.median_mm) << r.name;
    EXPECT_LT(best.mean_mm, mean.mean_mm) << r.name;
  }
  static EvaluationOptions options() {
    EvaluationOptions o;
    o.methods = {ShapeMethod::kMean, kDefaultShapeMethod};
    o.texture = false;
    return o;
  }
  static FaceModel* model_;
  static HeadDatabase* db_;
  static LandmarkDetector* detector_;
};
FaceModel* EvaluationSubset::model_ = nullptr;
HeadDatabase* EvaluationSubset::db_ = nullptr;
LandmarkDetector* EvaluationSubset::detector_ = nullptr;

TEST_F(EvaluationSubset, DefaultMethodBeatsTheMeanHeadOnInModelHeads) {
  const auto subjects = in_model_subjects(*model_, *detector_, 3);
  expect_default_beats_mean(evaluate_set("in-model", subjects, *model_, *db_, *detector_, options()));
}

TEST_F(EvaluationSubset, DefaultMethodBeatsTheMeanHeadOnOutOfModelHeads) {
  const SurreyModel sfm = SurreyModel::load_fixture();
  const auto subjects = out_of_model_subjects(sfm, *detector_, 3);
  expect_default_beats_mean(evaluate_set("out-of-model", subjects, *model_, *db_, *detector_, options()));
}

}  // namespace
}  // namespace headcast::eval
