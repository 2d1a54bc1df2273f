// core/texture/fill_tone: the fill next to the photo part takes the photo's tone, fades back
// to the average's away from it and at the head border, and is the plain shifted average
// when turned off.
#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/texture/fill_tone.h"

namespace headcast {
namespace {

constexpr int kSide = 512;

struct Scene {
  cv::Mat photo, alpha, average, ramp;
};
// The photo (warm skin) on the left half, fully used; the average (greyer) everywhere.
Scene scene() {
  Scene s{cv::Mat(kSide, kSide, CV_8UC3, cv::Scalar(110, 140, 190)), cv::Mat(kSide, kSide, CV_8U, cv::Scalar(0)),
          cv::Mat(kSide, kSide, CV_8UC3, cv::Scalar(130, 140, 160)), cv::Mat(64, 64, CV_32F, cv::Scalar(1))};
  s.alpha.colRange(0, kSide / 2).setTo(255);
  return s;
}

TEST(FillTone, TheFillMeetsThePhotoAndFadesBackToTheAverage) {
  const Scene s = scene();
  FillToneParams p;
  p.sigma = 0.03f;  // ~15 texels here
  cv::Mat fill;
  continue_photo_tone(s.photo, s.alpha, s.average, ToneShift{}, s.ramp, p, fill);
  // Right at the photo part's edge: the photo's colour, within a few levels.
  const cv::Vec3b edge = fill.at<cv::Vec3b>(kSide / 2, kSide / 2 + 2);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(edge[c], s.photo.at<cv::Vec3b>(0, 0)[c], 4) << "channel " << c;
  // Far from it (~10 sigma): the average's own colour.
  const cv::Vec3b far = fill.at<cv::Vec3b>(kSide / 2, kSide - 4);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(far[c], s.average.at<cv::Vec3b>(0, 0)[c], 2) << "channel " << c;
  // In between, it goes from one to the other without overshooting.
  for (int x = kSide / 2; x < kSide; x += 8) {
    const cv::Vec3b v = fill.at<cv::Vec3b>(kSide / 2, x);
    EXPECT_GE(v[0], 108) << x;
    EXPECT_LE(v[0], 132) << x;
  }
}

TEST(FillTone, TheHeadBorderKeepsTheAverageAndOffIsThePlainShift) {
  Scene s = scene();
  s.ramp.setTo(0);  // everything is head border: the face tile meets the head tile's colour
  cv::Mat fill;
  ToneShift tone;
  tone.gain[2] = 300;  // a redder person
  continue_photo_tone(s.photo, s.alpha, s.average, tone, s.ramp, FillToneParams{}, fill);
  const cv::Vec3b shifted = tone.apply(s.average.at<cv::Vec3b>(0, 0));
  EXPECT_EQ(fill.at<cv::Vec3b>(kSide / 2, kSide / 2 + 2), shifted);

  s = scene();
  FillToneParams off;
  off.enabled = false;
  continue_photo_tone(s.photo, s.alpha, s.average, tone, s.ramp, off, fill);
  EXPECT_EQ(fill.at<cv::Vec3b>(kSide / 2, kSide / 2 + 2), shifted);
  EXPECT_EQ(cv::countNonZero(fill.reshape(1) != cv::Mat(kSide, kSide, CV_8UC3, cv::Scalar(shifted[0], shifted[1], shifted[2])).reshape(1)), 0);
  EXPECT_THROW(continue_photo_tone(s.photo, s.alpha, s.average, tone, cv::Mat(4, 4, CV_8U), off, fill), Error);
}

}  // namespace
}  // namespace headcast
