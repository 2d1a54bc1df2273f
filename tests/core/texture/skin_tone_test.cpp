// The person's skin colour and the shift of the average texture onto it.
#include "core/texture/skin_tone.h"

#include <gtest/gtest.h>

#include <array>

#include "core/common/error.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

TEST(SkinTone, ShiftMovesTheAverageTexturesMedianOntoTheTarget) {
  const FaceUvLayout layout = face_uv_layout(test::ict_model(), 512);
  const cv::Mat average = make_skin_texture(layout);
  const cv::Mat skin = face_skin_mask(average.size(), layout.landmarks) & layout.chart;
  const cv::Vec3b from = median_bgr(average, skin);
  // Darker, lighter, and a strongly tinted target.
  for (const cv::Vec3b& target :
       {cv::Vec3b(60, 85, 130), cv::Vec3b(190, 205, 235), cv::Vec3b(90, 150, 160)}) {
    cv::Mat shifted;
    tone_shift(from, target).apply(average, shifted);
    const cv::Vec3b got = median_bgr(shifted, skin);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], target[c], 2) << "channel " << c;
  }
}

TEST(SkinTone, ShiftIsMonotoneExactAtTheMedianAndKeepsBlackAndTheIdentity) {
  const ToneShift t = tone_shift({120, 150, 200}, {80, 100, 140});
  for (int c = 0; c < 3; ++c) {
    for (int v = 1; v < 256; ++v) EXPECT_GE(t.apply(v, c), t.apply(v - 1, c));
    EXPECT_EQ(t.apply(0, c), 0);
  }
  EXPECT_EQ(t.apply(cv::Vec3b(120, 150, 200)), cv::Vec3b(80, 100, 140));
  const ToneShift brighter = tone_shift({60, 70, 90}, {200, 220, 250});  // gains > 1 saturate
  EXPECT_EQ(brighter.apply(cv::Vec3b(60, 70, 90)), cv::Vec3b(200, 220, 250));
  EXPECT_EQ(brighter.apply(cv::Vec3b(255, 255, 255)), cv::Vec3b(255, 255, 255));
  const ToneShift same = tone_shift({120, 150, 200}, {120, 150, 200});
  for (int v = 0; v < 256; ++v) EXPECT_EQ(same.apply(cv::Vec3b(v, v, v)), cv::Vec3b(v, v, v));
}

// The whole-image shift (16 pixels at a time, the rest of a row one byte at a time) against
// its definition, min(255, floor(v * gain / 256)) per channel: every byte value in every
// channel, gains that darken, keep, brighten and saturate, rows of 37 pixels (16 + 16 + 5)
// in a view into a wider image (rows not contiguous).
TEST(SkinTone, TheImageShiftIsTheDefinitionAtEveryPixel) {
  cv::Mat wide(64, 50, CV_8UC3);
  cv::randu(wide, cv::Scalar::all(0), cv::Scalar::all(256));
  for (int i = 0; i < 256; ++i) wide.at<cv::Vec3b>(i / 37, i % 37) = cv::Vec3b(i, 255 - i, i);
  const cv::Mat in = wide(cv::Rect(3, 0, 37, 64));
  for (const std::array<uint16_t, 3>& gains :
       {std::array<uint16_t, 3>{180, 256, 300}, std::array<uint16_t, 3>{1, 65535, 257},
        std::array<uint16_t, 3>{512, 100, 256}}) {
    ToneShift t;
    for (int c = 0; c < 3; ++c) t.gain[c] = gains[c];
    cv::Mat out;
    t.apply(in, out);
    ASSERT_EQ(out.size(), in.size());
    int wrong = 0;
    for (int y = 0; y < in.rows; ++y)
      for (int x = 0; x < in.cols; ++x)
        for (int c = 0; c < 3; ++c) {
          const int v = in.at<cv::Vec3b>(y, x)[c];
          const int want = std::min(255, v * gains[c] / 256);
          wrong += out.at<cv::Vec3b>(y, x)[c] != want;
        }
    EXPECT_EQ(wrong, 0) << "gains " << gains[0] << ", " << gains[1] << ", " << gains[2];
  }
}

TEST(SkinTone, MaskKeepsCheeksAndDropsEyesMouthAndBrows) {
  const FaceUvLayout layout = face_uv_layout(test::ict_model(), 1024);
  const Landmarks2d& lm = layout.landmarks;
  const cv::Mat mask = face_skin_mask(cv::Size(1024, 1024), lm);
  const auto at = [&](const cv::Point2f& p) {
    return mask.at<uint8_t>(cvRound(p.y - 0.5f), cvRound(p.x - 0.5f));
  };
  EXPECT_EQ(at(0.5f * (lm[2] + lm[31])), 255);   // right cheek
  EXPECT_EQ(at(0.5f * (lm[14] + lm[35])), 255);  // left cheek
  EXPECT_EQ(at(0.5f * (lm[37] + lm[41])), 0);    // inside the right eye
  EXPECT_EQ(at(0.5f * (lm[51] + lm[57])), 0);    // the mouth
  EXPECT_EQ(at(lm[19]), 0);                      // a brow
  EXPECT_EQ(at(cv::Point2f(5, 5)), 0);           // far outside the face
}

TEST(SkinTone, MedianOfAUniformPatchIsItsColourAndTooFewPixelsThrow) {
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  img(cv::Rect(0, 0, 10, 40)).setTo(cv::Scalar(200, 200, 200));  // a quarter elsewhere
  EXPECT_EQ(median_bgr(img, cv::Mat(40, 40, CV_8U, cv::Scalar(255))), cv::Vec3b(10, 20, 30));
  cv::Mat tiny = cv::Mat::zeros(40, 40, CV_8U);
  tiny(cv::Rect(0, 0, 3, 3)).setTo(255);
  EXPECT_THROW(median_bgr(img, tiny), Error);
  EXPECT_THROW(median_bgr(cv::Mat(40, 40, CV_8U), tiny), Error);
}

}  // namespace
}  // namespace headcast
