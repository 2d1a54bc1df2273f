// core/texture/fill_tone: the fill next to the photo part takes the photo's tone, fades back
// to the average's away from it and at the head border, and is the plain shifted average
// when turned off; it follows the photo's local tone along the edge (the membrane, not a
// wide average), and a gap enclosed by the photo takes the photo's colours on either
// side rather than the average's own features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <utility>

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
  Scene s{cv::Mat(kSide, kSide, CV_8UC3, cv::Scalar(110, 140, 190)),
          cv::Mat(kSide, kSide, CV_8U, cv::Scalar(0)),
          cv::Mat(kSide, kSide, CV_8UC3, cv::Scalar(130, 140, 160)),
          cv::Mat(64, 64, CV_32F, cv::Scalar(1))};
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
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(edge[c], s.photo.at<cv::Vec3b>(0, 0)[c], 4) << "channel " << c;
  // Far from it (~10 sigma): the average's own colour.
  const cv::Vec3b far = fill.at<cv::Vec3b>(kSide / 2, kSide - 4);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(far[c], s.average.at<cv::Vec3b>(0, 0)[c], 2) << "channel " << c;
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
  EXPECT_EQ(
      cv::countNonZero(fill.reshape(1) != cv::Mat(kSide, kSide, CV_8UC3,
                                                  cv::Scalar(shifted[0], shifted[1], shifted[2]))
                                              .reshape(1)),
      0);
  EXPECT_THROW(
      continue_photo_tone(s.photo, s.alpha, s.average, tone, cv::Mat(4, 4, CV_8U), off, fill),
      Error);
}

// The photo's left half darkens from top to bottom (a shading ramp); the fill right of
// its edge must follow the local tone, where plain push-pull takes a wide block's mean.
TEST(FillTone, TheFillFollowsThePhotosLocalToneAlongTheEdge) {
  Scene s = scene();
  for (int y = 0; y < kSide; ++y) {
    const int v = 200 - (140 * y) / kSide;
    s.photo.row(y).setTo(cv::Scalar(v * 0.7, v * 0.85, v));
  }
  FillToneParams p;
  p.colour_reach = 0;  // the difference continuation alone: the membrane's job
  cv::Mat fill;
  continue_photo_tone(s.photo, s.alpha, s.average, ToneShift{}, s.ramp, p, fill);
  for (int y = 64; y < kSide - 64; y += 64) {
    const int x = kSide / 2 + 3;
    EXPECT_NEAR(fill.at<cv::Vec3b>(y, x)[2], s.photo.at<cv::Vec3b>(y, 0)[2], 5) << "row " << y;
  }
  // Plain push-pull (no relaxation) does not: the check above can fail.
  p.relax = 0;
  continue_photo_tone(s.photo, s.alpha, s.average, ToneShift{}, s.ramp, p, fill);
  double worst = 0;
  for (int y = 64; y < kSide - 64; y += 64)
    worst = std::max(worst, std::abs(double(fill.at<cv::Vec3b>(y, kSide / 2 + 3)[2]) -
                                     s.photo.at<cv::Vec3b>(y, 0)[2]));
  EXPECT_GT(worst, 5);
}

// A horizontal gap (a lid rim, a lip seam: no view sees into it) between a dark photo
// above and a light one below, with the average's own red feature (its lips) inside.
TEST(FillTone, AnEnclosedGapTakesThePhotoOnEitherSideNotTheAveragesFeature) {
  Scene s = scene();
  const cv::Vec3b dark(60, 70, 100), light(120, 140, 180);
  s.photo.rowRange(0, kSide / 2).setTo(cv::Scalar(dark[0], dark[1], dark[2]));
  s.photo.rowRange(kSide / 2, kSide).setTo(cv::Scalar(light[0], light[1], light[2]));
  s.alpha.setTo(255);
  const cv::Range gap(kSide / 2 - 16, kSide / 2 + 16);
  s.alpha.rowRange(gap).setTo(0);
  s.average.rowRange(gap).setTo(cv::Scalar(105, 105, 200));  // redder than the skin around it
  cv::Mat fill;
  continue_photo_tone(s.photo, s.alpha, s.average, ToneShift{}, s.ramp, FillToneParams{}, fill);
  const int x = kSide / 4;
  // A quarter into the gap from each edge: still that side's colour (a membrane would be a
  // quarter of the way to the other side's).
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(fill.at<cv::Vec3b>(gap.start + 8, x)[c], dark[c], 13) << "channel " << c;
    EXPECT_NEAR(fill.at<cv::Vec3b>(gap.end - 9, x)[c], light[c], 13) << "channel " << c;
  }
  // In the middle: between the two, and none of the average's red.
  const cv::Vec3b mid = fill.at<cv::Vec3b>(kSide / 2, x);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(mid[c], dark[c] - 4) << "channel " << c;
    EXPECT_LE(mid[c], light[c] + 4) << "channel " << c;
  }
  // The difference continuation alone keeps the feature: the red stands out (the
  // average's red 200 plus the photo's mean difference from the average's skin, -20).
  FillToneParams difference_only;
  difference_only.colour_reach = 0;
  continue_photo_tone(s.photo, s.alpha, s.average, ToneShift{}, s.ramp, difference_only, fill);
  EXPECT_GT(fill.at<cv::Vec3b>(kSide / 2, x)[2], mid[2] + 25);
}

// The one-pass upsample-and-add against the two OpenCV calls it replaced (cv::resize's
// INTER_LINEAR into CV_16SC3, cv::add of mixed types saturating to bytes): random
// differences of either sign large enough to saturate, the fill's 8x and an odd ratio.
TEST(FillTone, TheUpsampledDifferenceIsOpenCvsResizeAndAddWithinALevel) {
  cv::RNG rng(5);
  for (const auto& [low_size, size] : {std::pair<cv::Size, cv::Size>{{64, 64}, {512, 512}},
                                       std::pair<cv::Size, cv::Size>{{37, 23}, {300, 170}}}) {
    cv::Mat low(low_size, CV_16SC3), image(size, CV_8UC3);
    rng.fill(low, cv::RNG::UNIFORM, -300, 300);
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    cv::Mat up, want;
    cv::resize(low, up, size, 0, 0, cv::INTER_LINEAR);
    cv::add(image, up, want, cv::noArray(), CV_8UC3);
    cv::Mat got = image.clone();
    add_upsampled(low, got);
    cv::Mat d;
    cv::absdiff(got, want, d);
    double worst = 0;
    cv::minMaxLoc(d.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, 1.0) << low_size << " -> " << size;
    const int off = cv::countNonZero(d.reshape(1));
    EXPECT_LT(off, 0.02 * d.total() * 3) << low_size << " -> " << size;
    std::printf("%dx%d -> %dx%d: %d of %zu values one level off\n", low_size.width, low_size.height,
                size.width, size.height, off, d.total() * 3);
  }
  cv::Mat image(8, 8, CV_8UC3);
  EXPECT_THROW(add_upsampled(cv::Mat(2, 2, CV_32FC3), image), Error);
}

// The grid's cell means in one pass against the OpenCV calls they replaced, exactly: the
// masked photo, the mask and the fill, INTER_AREA to the grid, at the tile's ratio (8) and
// at one the grid does not divide (the calls themselves then), and with cells of more rows
// than 16-bit sums hold.
TEST(FillTone, TheCellMeansAreOpenCvsAreaResizeExactly) {
  cv::RNG rng(11);
  for (const auto& [size, grid] : {std::pair<cv::Size, cv::Size>{{512, 512}, {64, 64}},
                                   std::pair<cv::Size, cv::Size>{{96, 40}, {12, 10}},
                                   std::pair<cv::Size, cv::Size>{{100, 70}, {30, 20}},
                                   std::pair<cv::Size, cv::Size>{{16, 1200}, {2, 2}}}) {
    cv::Mat photo(size, CV_8UC3), alpha(size, CV_8U), fill(size, CV_8UC3);
    rng.fill(photo, cv::RNG::UNIFORM, 0, 256);
    rng.fill(fill, cv::RNG::UNIFORM, 0, 256);
    rng.fill(alpha, cv::RNG::UNIFORM, 240, 256);  // about 1 in 5 texels below 253
    const cv::Mat used = alpha >= 253;
    cv::Mat photo_only(size, CV_8UC3, cv::Scalar::all(0));
    photo.copyTo(photo_only, used);
    cv::Mat want_p, want_u, want_f, got_p, got_u, got_f;
    cv::resize(photo_only, want_p, grid, 0, 0, cv::INTER_AREA);
    cv::resize(used, want_u, grid, 0, 0, cv::INTER_AREA);
    cv::resize(fill, want_f, grid, 0, 0, cv::INTER_AREA);
    cell_means(photo, alpha, fill, grid, got_p, got_u, got_f);
    EXPECT_EQ(cv::norm(got_p, want_p, cv::NORM_INF), 0) << size << " -> " << grid;
    EXPECT_EQ(cv::norm(got_u, want_u, cv::NORM_INF), 0) << size << " -> " << grid;
    EXPECT_EQ(cv::norm(got_f, want_f, cv::NORM_INF), 0) << size << " -> " << grid;
  }
}

}  // namespace
}  // namespace headcast
