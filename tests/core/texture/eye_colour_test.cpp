// core/texture/eye_colour: the iris and sclera colours of drawn eyes (sclera, iris, pupil,
// dark lid margins) come back from the lid landmarks; closed eyes give none.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/texture/eye_colour.h"

namespace headcast {
namespace {

const cv::Vec3b kSkin(140, 166, 212), kSclera(225, 232, 238), kPupil(20, 20, 22), kLid(50, 60, 80);

struct Scene {
  cv::Mat image;
  Landmarks2d landmarks;
};

// Two eyes 120 px apart: an almond of half-width 30 and half-height `open` px, the iris a
// disc of radius 11 around the centre with a pupil of 4, the lid margin a 2 px dark line.
Scene scene(const cv::Vec3b& iris, float open = 12.f) {
  Scene s{cv::Mat(240, 320, CV_8UC3, cv::Scalar(kSkin[0], kSkin[1], kSkin[2])), {}};
  for (cv::Point2f& p : s.landmarks) p = {160, 200};
  for (int e = 0; e < 2; ++e) {
    const cv::Point2f c(100.f + 120.f * e, 120.f);
    const int first = e == 0 ? 36 : 42;
    // iBUG order: outer corner, two upper lid points, inner corner, two lower lid points
    // (mirrored for the second eye does not matter here).
    const cv::Point2f offsets[6] = {{-30, 0}, {-10, -open}, {10, -open},
                                    {30, 0},  {10, open},   {-10, open}};
    std::vector<cv::Point> outline;
    for (int i = 0; i < 6; ++i) {
      s.landmarks[first + i] = c + offsets[i];
      outline.push_back(s.landmarks[first + i]);
    }
    cv::Mat eye(s.image.size(), CV_8U, cv::Scalar(0));
    cv::fillPoly(eye, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255));
    cv::Mat layer = s.image.clone();
    layer.setTo(cv::Scalar(kSclera[0], kSclera[1], kSclera[2]));
    cv::circle(layer, c, 11, cv::Scalar(iris[0], iris[1], iris[2]), cv::FILLED);
    cv::circle(layer, c, 4, cv::Scalar(kPupil[0], kPupil[1], kPupil[2]), cv::FILLED);
    layer.copyTo(s.image, eye);
    cv::polylines(s.image, std::vector<std::vector<cv::Point>>{outline}, true,
                  cv::Scalar(kLid[0], kLid[1], kLid[2]), 2);
  }
  return s;
}

void expect_near(const cv::Vec3b& got, const cv::Vec3b& want, int tolerance, const char* what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tolerance) << what << ", channel " << c;
}

TEST(EyeColour, TheIrisAndScleraOfOpenEyesComeBack) {
  for (const cv::Vec3b& iris :
       {cv::Vec3b(150, 115, 75), cv::Vec3b(45, 70, 105), cv::Vec3b(75, 120, 95)}) {
    const Scene s = scene(iris);
    const auto e = estimate_eye_colours(s.image, s.landmarks);
    ASSERT_TRUE(e.has_value());
    expect_near(e->iris, iris, 6, "iris");
    ASSERT_TRUE(e->sclera.has_value());
    expect_near(*e->sclera, kSclera, 6, "sclera");
  }
}

TEST(EyeColour, ClosedOrMissingEyesGiveNone) {
  Scene s = scene(cv::Vec3b(150, 115, 75), 0.5f);
  EXPECT_FALSE(estimate_eye_colours(s.image, s.landmarks).has_value());
  s = scene(cv::Vec3b(150, 115, 75));
  s.landmarks[37].x = std::nanf("");
  EXPECT_FALSE(estimate_eye_colours(s.image, s.landmarks).has_value());
  EXPECT_THROW(estimate_eye_colours(cv::Mat(), s.landmarks), Error);
}

TEST(EyeColour, AShadowedOrTintedScleraIsNotTaken) {
  // A sclera as dark as the skin (deep shadow) is no clearer than the iris: the default stays.
  Scene s = scene(cv::Vec3b(150, 115, 75));
  cv::Mat shade = s.image.clone();
  for (int y = 0; y < shade.rows; ++y)
    for (int x = 0; x < shade.cols; ++x)
      if (shade.at<cv::Vec3b>(y, x) == kSclera)
        shade.at<cv::Vec3b>(y, x) = cv::Vec3b(140, 120, 100);
  const auto e = estimate_eye_colours(shade, s.landmarks);
  ASSERT_TRUE(e.has_value());
  EXPECT_FALSE(e->sclera.has_value());
}

}  // namespace
}  // namespace headcast
