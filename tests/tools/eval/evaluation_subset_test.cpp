// docs/EVALUATION.md's evaluation in CI: on the 12 in-model and 12 out-of-model (Surrey)
// test heads of the reported table, seen in dlib-detected frontal and ±30 degree stills,
// the default shape method must beat the average head by at least kRequiredGain (5 %) on
// the median and on the mean NoW-style error. So a regression to the mean head (gain 0)
// fails by the whole 5 %, not by hundredths of a millimetre; three heads per set were
// too few for that (their median gain out-of-model was 1 %). Without texture and with
// two methods this takes ~1 min on 2 cores. (tools/method_eval runs the full table.)
#include <gtest/gtest.h>

#include <cstdio>

#include "core/database/database_cache.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "tools/eval/method_evaluation.h"
#include "tools/eval/surrey_model.h"

namespace headcast::eval {
namespace {

constexpr int kHeadsPerSet = 12;         // the reported sets (docs/EVALUATION.md)
constexpr double kRequiredGain = 0.05;   // default vs mean head, median and mean

double gain(double best, double mean) { return 1 - best / mean; }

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
    const double median_gain = gain(best.median_mm, mean.median_mm), mean_gain = gain(best.mean_mm, mean.mean_mm);
    std::printf("[ gate ] %s: %s is %.1f %% below the mean head in median (%.3f vs %.3f mm) and %.1f %% in mean "
                "(%.3f vs %.3f mm); required: %.0f %% each, so the margin over the bound is %.1f and %.1f points\n",
                r.name.c_str(), shape_method_name(best.method), 100 * median_gain, best.median_mm, mean.median_mm,
                100 * mean_gain, best.mean_mm, mean.mean_mm, 100 * kRequiredGain, 100 * (median_gain - kRequiredGain),
                100 * (mean_gain - kRequiredGain));
    EXPECT_LT(best.median_mm, mean.median_mm) << r.name;
    EXPECT_LT(best.mean_mm, mean.mean_mm) << r.name;
    EXPECT_GE(median_gain, kRequiredGain) << r.name << ": median";
    EXPECT_GE(mean_gain, kRequiredGain) << r.name << ": mean";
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
  const auto subjects = in_model_subjects(*model_, *detector_, kHeadsPerSet);
  expect_default_beats_mean(evaluate_set("in-model", subjects, *model_, *db_, *detector_, options()));
}

TEST_F(EvaluationSubset, DefaultMethodBeatsTheMeanHeadOnOutOfModelHeads) {
  const SurreyModel sfm = SurreyModel::load_fixture();
  const auto subjects = out_of_model_subjects(sfm, *detector_, kHeadsPerSet);
  expect_default_beats_mean(evaluate_set("out-of-model", subjects, *model_, *db_, *detector_, options()));
}

}  // namespace
}  // namespace headcast::eval
