// The evaluation's test heads (tools/eval/eval_scenes.h): truth, conventions, and that
// dlib sees the renders as faces with the landmarks where the truth says.
#include "tools/eval/eval_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "tools/eval/surrey_model.h"

namespace headcast::eval {
namespace {

LandmarkDetector& detector() {
  static const std::unique_ptr<LandmarkDetector> d = make_dlib_landmark_detector();
  return *d;
}
const FaceModel& ict() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}
const SurreyModel& sfm() {
  static const SurreyModel m = SurreyModel::load_fixture();
  return m;
}
const std::vector<EvalSubject>& in_model() {
  static const std::vector<EvalSubject> s = in_model_subjects(ict(), detector(), 4, 777);
  return s;
}
const std::vector<EvalSubject>& out_of_model() {
  static const std::vector<EvalSubject> s = out_of_model_subjects(sfm(), detector(), 4, 2016);
  return s;
}
std::vector<const EvalSubject*> all_subjects() {
  std::vector<const EvalSubject*> out;
  for (const auto& s : in_model()) out.push_back(&s);
  for (const auto& s : out_of_model()) out.push_back(&s);
  return out;
}

double dist(const cv::Point2f& a, const cv::Point2f& b) { return cv::norm(a - b); }

// 255 where the image is not the background colour, dilated by `grow` pixels.
cv::Mat head_mask(const cv::Mat& image, const cv::Vec3b& background, int grow) {
  cv::Mat mask(image.size(), CV_8U);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      mask.at<uchar>(y, x) = image.at<cv::Vec3b>(y, x) != background ? 255 : 0;
  cv::dilate(mask, mask, cv::Mat(), cv::Point(-1, -1), grow);
  return mask;
}

TEST(EvalScene, TruthIsTheFaceInMillimetres) {
  for (const EvalSubject* s : all_subjects()) {
    SCOPED_TRACE(s->name);
    const auto& v = s->truth.vertices_mm;
    ASSERT_FALSE(v.empty());
    for (int32_t i : s->truth.triangles) ASSERT_TRUE(i >= 0 && size_t(3 * i) < v.size());
    // Outer eye corners (NoW points 0 and 3) of an adult: 80-115 mm apart.
    const double eyes = (s->now_landmarks_mm[0] - s->now_landmarks_mm[3]).norm();
    EXPECT_GT(eyes, 80);
    EXPECT_LT(eyes, 115);
    // The scan points surround the nose tip (NoW point 4) within the radius, and there
    // are enough of them to stand for a face scan.
    EXPECT_GT(s->scan_points_mm.size() / 3, 1500u);
    for (size_t i = 0; i < s->scan_points_mm.size(); i += 3) {
      const Eigen::Vector3d p(s->scan_points_mm[i], s->scan_points_mm[i + 1],
                              s->scan_points_mm[i + 2]);
      ASSERT_LE((p - s->now_landmarks_mm[4]).norm(), kScanRadiusMm + 1e-3);
    }
    EXPECT_EQ(s->out_of_model, s->name.rfind("sfm-", 0) == 0);
  }
  // The SFM's nose tip (its vertex 114) is the forward-most landmark; the mouth corners are
  // below it and the eyes above it (+y up, +z forward in mm for both models).
  for (const EvalSubject* s : all_subjects()) {
    const auto& L = s->now_landmarks_mm;
    EXPECT_GT(L[4].z(), L[0].z() + 10) << s->name;
    EXPECT_GT(L[0].y(), L[4].y() + 20) << s->name;
    EXPECT_LT(L[5].y(), L[4].y() - 10) << s->name;
    EXPECT_LT(L[0].x(), L[3].x()) << s->name << ": the subject's right eye (37) has x < 0";
  }
}

TEST(EvalScene, LandmarkProjectionsLieOnTheRenderedFace) {
  for (const EvalSubject* s : all_subjects()) {
    for (const EvalStill& still : standard_views(*s)) {
      SCOPED_TRACE(s->name + " " + slot_name(still.slot));
      const EvalFrame& f = still.frame;
      ASSERT_EQ(f.image.size(), cv::Size(640, 480));
      EXPECT_EQ(f.intrinsics.fx, 640);
      EXPECT_EQ(f.camera.fx, 640);
      // The rendered head, grown by 2 px: the jaw points lie on the silhouette and the
      // inner lip points on the lip line, where a pixel may show the background.
      const cv::Mat face = head_mask(f.image, s->mesh.background, 2);
      int defined = 0, on_face = 0;
      for (int i = 0; i < 68; ++i) {
        if (!f.defined[i]) {
          EXPECT_TRUE(std::isnan(f.landmarks[i].x));
          continue;
        }
        ++defined;
        const cv::Point p(int(f.landmarks[i].x), int(f.landmarks[i].y));
        ASSERT_TRUE(p.x >= 0 && p.y >= 0 && p.x < 640 && p.y < 480);
        on_face += face.at<uchar>(p) != 0;
      }
      EXPECT_EQ(defined, s->out_of_model ? 50 : 68);
      EXPECT_EQ(on_face, defined);
      // The face (brows to chin) is about 200 px tall.
      const double h = f.landmarks[8].y - 0.5 * (f.landmarks[19].y + f.landmarks[24].y);
      EXPECT_GT(h, 150);
      EXPECT_LT(h, 240);
    }
  }
}

TEST(EvalScene, YawSignConventionIsTheSameForIctAndSurreyHeads) {
  // camera.h: yaw > 0 turns the head to the subject's left, the nose to image right; at
  // yaw -30 (Slot::kLeft) the camera sees the subject's left cheek, so the subject's left
  // eye (46) is further from the nose in the image than the right eye (37).
  for (const EvalSubject* s : {&in_model()[0], &out_of_model()[0]}) {
    SCOPED_TRACE(s->name);
    for (const double yaw : {-30.0, 30.0}) {
      const EvalFrame f = s->render({yaw, 0, 0});
      const cv::Point2f eyes = 0.5f * (f.landmarks[36] + f.landmarks[45]);
      EXPECT_EQ(f.landmarks[30].x > eyes.x, yaw > 0) << "yaw " << yaw;
      EXPECT_EQ(dist(f.landmarks[45], f.landmarks[30]) > dist(f.landmarks[36], f.landmarks[30]),
                yaw < 0)
          << "yaw " << yaw;
      // PnP on the exact landmarks with the subject's own landmark vertices gives the yaw
      // back in camera.h's convention.
      std::vector<cv::Point2f> img;
      std::vector<Eigen::Vector3d> obj;
      for (int i = 0; i < 68; ++i) {
        if (!f.defined[i]) continue;
        img.push_back(f.landmarks[i]);
        const int v = s->mesh.landmark_vertex[i];
        obj.emplace_back(s->mesh.vertices_cm[3 * v], s->mesh.vertices_cm[3 * v + 1],
                         s->mesh.vertices_cm[3 * v + 2]);
      }
      const HeadPose pose = solve_head_pose(img, obj, f.intrinsics);
      EXPECT_NEAR(pose.yaw_deg, yaw, 0.1);
      EXPECT_NEAR(pose.pitch_deg, 0, 0.1);
    }
  }
  // The standard views use the same convention: Slot::kLeft is yaw -30.
  EXPECT_EQ(standard_views(out_of_model()[0])[1].slot, Slot::kLeft);
  EXPECT_DOUBLE_EQ(standard_views(out_of_model()[0])[1].frame.rotation.yaw_deg, -30);
}

TEST(EvalScene, SubjectsAndViewsAreDeterministicAndSeedsDiffer) {
  const std::vector<EvalSubject> again = out_of_model_subjects(sfm(), detector(), 2, 2016);
  const std::vector<EvalSubject> other = out_of_model_subjects(sfm(), detector(), 1, 2017);
  EXPECT_EQ(again[1].truth.vertices_mm, out_of_model()[1].truth.vertices_mm);
  EXPECT_NE(again[0].truth.vertices_mm, again[1].truth.vertices_mm);
  EXPECT_NE(other[0].truth.vertices_mm, out_of_model()[0].truth.vertices_mm);
  const std::vector<EvalStill> a = standard_views(again[0]), b = standard_views(out_of_model()[0]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cv::norm(a[i].frame.image, b[i].frame.image, cv::NORM_INF), 0);
    EXPECT_EQ(a[i].frame.rotation.pitch_deg, b[i].frame.rotation.pitch_deg);
    EXPECT_LE(std::abs(a[i].frame.rotation.pitch_deg), 3);
    EXPECT_LE(std::abs(a[i].frame.rotation.roll_deg), 3);
  }
  // Each view has its own lighting.
  EXPECT_NE(a[0].lighting.lights[0].intensity, a[1].lighting.lights[0].intensity);
  // The in-model heads too; they differ from each other.
  const std::vector<EvalSubject> ict_again = in_model_subjects(ict(), detector(), 1, 777);
  EXPECT_EQ(ict_again[0].truth.vertices_mm, in_model()[0].truth.vertices_mm);
  EXPECT_EQ(cv::norm(standard_views(ict_again[0])[2].frame.image,
                     standard_views(in_model()[0])[2].frame.image, cv::NORM_INF),
            0);
  EXPECT_NE(in_model()[0].truth.vertices_mm, in_model()[1].truth.vertices_mm);
}

// Normalised mean error of the detected points over the defined ones, by the outer
// inter-ocular distance (iBUG 37-46) of the truth.
double nme(const FaceLandmarks& det, const EvalFrame& f, bool inner_only) {
  double sum = 0;
  int n = 0;
  for (int i = inner_only ? 17 : 0; i < 68; ++i) {
    if (!f.defined[i] || (inner_only && (i == 60 || i == 64))) continue;
    sum += dist(det.points[i], f.landmarks[i]);
    ++n;
  }
  return sum / n / dist(f.landmarks[36], f.landmarks[45]);
}

TEST(EvalScene, DlibFindsExactlyOneFaceInEveryStandardViewWithSmallLandmarkError) {
  for (const bool oom : {false, true}) {
    double sum = 0, sum_inner = 0, worst = 0;
    int n = 0;
    for (const EvalSubject& s : oom ? out_of_model() : in_model()) {
      for (const EvalStill& still : standard_views(s)) {
        SCOPED_TRACE(s.name + " " + slot_name(still.slot));
        const std::vector<FaceLandmarks> faces = detector().detect(still.frame.image);
        ASSERT_EQ(faces.size(), 1u);
        const double e = nme(faces[0], still.frame, false),
                     e_inner = nme(faces[0], still.frame, true);
        EXPECT_LT(e, 0.10);
        std::printf("  %-14s %-7s NME %.3f (18-68: %.3f)  %s\n", s.name.c_str(),
                    slot_name(still.slot), e, e_inner, s.photo.c_str());
        sum += e, sum_inner += e_inner, worst = std::max(worst, e), ++n;
      }
    }
    std::printf("%s: %d views, mean NME %.3f (points 18-68: %.3f), worst %.3f\n",
                oom ? "out-of-model (SFM)" : "in-model (ICT)", n, sum / n, sum_inner / n, worst);
  }
}

TEST(EvalScene, WritesStillsAsPngAndJson) {
  const EvalSubject& s = out_of_model()[0];
  const std::string dir =
      (std::filesystem::temp_directory_path() / "headcast_eval_scene_test").string();
  std::filesystem::remove_all(dir);
  const std::vector<EvalStill> stills = standard_views(s);
  write_stills(dir, s, stills);
  std::ifstream in(dir + "/" + s.name + ".json");
  ASSERT_TRUE(in) << dir;
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["name"], s.name);
  EXPECT_TRUE(j["out_of_model"].get<bool>());
  ASSERT_EQ(j["stills"].size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const nlohmann::json& st = j["stills"][k];
    EXPECT_EQ(st["slot"], slot_name(stills[k].slot));
    EXPECT_DOUBLE_EQ(st["yaw_deg"].get<double>(), stills[k].frame.rotation.yaw_deg);
    EXPECT_DOUBLE_EQ(st["intrinsics"]["fx"].get<double>(), 640);
    ASSERT_EQ(st["landmarks"].size(), 68u);
    EXPECT_TRUE(st["landmarks"][0].is_null());
    EXPECT_NEAR(st["landmarks"][30][0].get<double>(), stills[k].frame.landmarks[30].x, 1e-3);
    const cv::Mat png = cv::imread(dir + "/" + st["image"].get<std::string>());
    ASSERT_FALSE(png.empty());
    EXPECT_EQ(cv::norm(png, stills[k].frame.image, cv::NORM_INF), 0);
  }
}

}  // namespace
}  // namespace headcast::eval
