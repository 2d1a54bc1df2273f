// The paper's warp: a triangulated point set moved to other positions carries the image
// content with it, triangle by triangle.
#include "core/texture/piecewise_affine.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/error.h"

namespace headcast {
namespace {

constexpr int kSquare = 32, kBoard = 10;  // a 10 x 10 board of 32 px squares

cv::Mat checkerboard() {
  cv::Mat img(kSquare * kBoard, kSquare * kBoard, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = ((x / kSquare + y / kSquare) % 2) ? cv::Vec3b(230, 230, 230) : cv::Vec3b(25, 25, 25);
  return img;
}

// Where triangle t's affine map sends p (p inside that triangle of `from`).
cv::Point2f map_point(const cv::Point2f& p, const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to,
                      const std::vector<cv::Vec3i>& tris, bool* found) {
  for (const cv::Vec3i& t : tris) {
    const cv::Point2f a = from[t[0]], b = from[t[1]], c = from[t[2]];
    const float det = (b - a).cross(c - a);
    const float l1 = (p - a).cross(c - a) / det, l2 = (b - a).cross(p - a) / det;
    if (l1 < -1e-4f || l2 < -1e-4f || l1 + l2 > 1 + 1e-4f) continue;
    *found = true;
    return to[t[0]] + l1 * (to[t[1]] - to[t[0]]) + l2 * (to[t[2]] - to[t[0]]);
  }
  *found = false;
  return p;
}

TEST(PiecewiseAffine, MovesCheckerboardCornersWhereTheTrianglesSendThem) {
  const cv::Mat src = checkerboard();
  // A 5 x 5 grid of control points over the board (corners included), each moved by up
  // to 12 px: every triangle gets its own affine map.
  std::vector<cv::Point2f> from, to;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> jitter(-12.f, 12.f);
  const float step = src.cols / 4.f;
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 4; ++i) {
      from.emplace_back(i * step, j * step);
      const bool border = i == 0 || j == 0 || i == 4 || j == 4;
      to.emplace_back(40.f + i * step * 1.1f + (border ? 0.f : jitter(rng)), 30.f + j * step * 0.95f + (border ? 0.f : jitter(rng)));
    }
  const std::vector<cv::Vec3i> tris = delaunay_triangles(from);
  ASSERT_EQ(tris.size(), 32u);  // 16 cells, two triangles each
  cv::Mat dst, mask;
  warp_piecewise_affine(src, from, to, tris, cv::Size(460, 400), dst, mask);
  cv::Mat grey;
  cv::cvtColor(dst, grey, cv::COLOR_BGR2GRAY);

  int checked = 0;
  for (int j = 1; j < kBoard; ++j)
    for (int i = 1; i < kBoard; ++i) {
      bool found = false;
      const cv::Point2f expected = map_point(cv::Point2f(i * kSquare, j * kSquare), from, to, tris, &found);
      ASSERT_TRUE(found);
      // Start the sub-pixel corner search 2 px off, so it has to find the corner itself.
      std::vector<cv::Point2f> corner{expected + cv::Point2f(2.f, -1.5f)};
      cv::cornerSubPix(grey, corner, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.01));
      // cornerSubPix works in pixel-centre coordinates; ours put centres at +0.5.
      const cv::Point2f measured = corner[0] + cv::Point2f(0.5f, 0.5f);
      EXPECT_LT(cv::norm(measured - expected), 1.0) << "corner " << i << "," << j;
      ++checked;
    }
  EXPECT_EQ(checked, 81);
  // Everything inside the warped board is drawn; nothing outside it.
  EXPECT_EQ(mask.at<uint8_t>(200, 230), 255);
  EXPECT_EQ(mask.at<uint8_t>(5, 5), 0);
}

TEST(PiecewiseAffine, OneGlobalAffineMatchesWarpAffine) {
  const cv::Mat src = checkerboard();
  const std::vector<cv::Point2f> from{{0, 0}, {320, 0}, {320, 320}, {0, 320}};
  const cv::Matx23f a(0.8f, 0.3f, 20.f, -0.2f, 0.9f, 60.f);
  std::vector<cv::Point2f> to;
  for (const cv::Point2f& p : from) to.push_back(a * cv::Vec3f(p.x, p.y, 1.f));
  cv::Mat dst, mask, ref;
  warp_piecewise_affine(src, from, to, delaunay_triangles(from), cv::Size(400, 400), dst, mask);
  // OpenCV's pixel centres are at integers, ours at +0.5: the same map in its terms.
  const cv::Matx23f shift(a(0, 0), a(0, 1), a(0, 2) + 0.5f * (a(0, 0) + a(0, 1)) - 0.5f,
                          a(1, 0), a(1, 1), a(1, 2) + 0.5f * (a(1, 0) + a(1, 1)) - 0.5f);
  cv::warpAffine(src, ref, shift, dst.size(), cv::INTER_LINEAR);
  cv::Mat inner;
  cv::erode(mask, inner, cv::Mat(), cv::Point(-1, -1), 2);
  cv::Mat diff, blue;
  cv::absdiff(dst, ref, diff);
  cv::extractChannel(diff, blue, 0);  // the board is grey: one channel tells all
  double worst = 0;
  cv::minMaxLoc(blue, nullptr, &worst, nullptr, nullptr, inner);
  EXPECT_LT(cv::mean(blue, inner)[0], 0.5);
  // Only the fixed-point weights (1/16 px) differ from OpenCV's (1/32 px), at edges.
  EXPECT_LT(worst, 16);
  EXPECT_GT(cv::countNonZero(inner), 50000);
}

TEST(PiecewiseAffine, RejectsBadInput) {
  EXPECT_THROW(delaunay_triangles({{0, 0}, {1, 1}}), Error);
  EXPECT_THROW(delaunay_triangles({{0, 0}, {0, 0}, {0, 0}, {1, 1}}), Error);
  cv::Mat dst, mask;
  const cv::Mat grey(10, 10, CV_8U, cv::Scalar(0));
  EXPECT_THROW(warp_piecewise_affine(grey, {{0, 0}, {9, 0}, {0, 9}}, {{0, 0}, {9, 0}, {0, 9}}, {{0, 1, 2}},
                                     cv::Size(10, 10), dst, mask),
               Error);
  const cv::Mat bgr(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(warp_piecewise_affine(bgr, {{0, 0}, {9, 0}, {0, 9}}, {{0, 0}, {9, 0}, {0, 9}}, {{0, 1, 5}},
                                     cv::Size(10, 10), dst, mask),
               Error);
}

}  // namespace
}  // namespace headcast
