#include "core/tracking/face_patch.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace headcast {

cv::Mat face_patch(const cv::Mat& image, const cv::Rect2f& box) {
  cv::Mat patch = cv::Mat::zeros(kFacePatchSize, kFacePatchSize, CV_32F);
  const cv::Rect r = cv::Rect(box) & cv::Rect(0, 0, image.cols, image.rows);
  // A face mostly outside the image has nothing to compare.
  if (r.area() < 0.5 * box.area() || r.width < 4 || r.height < 4) return patch;
  cv::Mat small, gray;
  cv::resize(image(r), small, {kFacePatchSize, kFacePatchSize}, 0, 0, cv::INTER_AREA);
  if (small.channels() == 3) cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
  else gray = small;
  gray.convertTo(patch, CV_32F);
  patch -= cv::mean(patch)[0];
  const double n = cv::norm(patch);
  // Below ~1 grey level of contrast per pixel the patch is a flat wall: no texture to match.
  if (n < kFacePatchSize) patch.setTo(0);
  else patch /= n;
  return patch;
}

double patch_similarity(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return 0;
  return a.dot(b);  // both zero-mean, unit norm (or all zero)
}

}  // namespace headcast
