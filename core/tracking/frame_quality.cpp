#include "core/tracking/frame_quality.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace headcast {
namespace {
constexpr int kSharpnessSize = 96;
}

double face_sharpness(const cv::Mat& image, const cv::Rect2f& box) {
  const cv::Rect r = cv::Rect(box) & cv::Rect(0, 0, image.cols, image.rows);
  if (r.width < 8 || r.height < 8) return 0;
  cv::Mat crop = image(r), gray, small, lap;
  if (crop.channels() == 3) cv::cvtColor(crop, gray, cv::COLOR_BGR2GRAY);
  else if (crop.channels() == 4) cv::cvtColor(crop, gray, cv::COLOR_BGRA2GRAY);
  else gray = crop;
  cv::resize(gray, small, {kSharpnessSize, kSharpnessSize}, 0, 0, cv::INTER_AREA);
  cv::Laplacian(small, lap, CV_32F);
  cv::Scalar m, sd_lap, sd_img;
  cv::meanStdDev(lap, m, sd_lap);
  cv::meanStdDev(small, m, sd_img);
  const double contrast = sd_img[0] * sd_img[0];
  if (contrast < 1) return 0;  // a flat patch has no edges to be sharp
  return 100 * sd_lap[0] * sd_lap[0] / contrast;
}

double face_height(const std::array<cv::Point2f, 68>& p) {
  float y0 = p[0].y, y1 = p[0].y;
  for (const cv::Point2f& q : p) y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  return y1 - y0;
}

double landmark_speed(const std::array<cv::Point2f, 68>& now,
                      const std::array<cv::Point2f, 68>& before, double dt_s) {
  const double h = face_height(now);
  if (!(dt_s > 0) || !(h > 0)) return 0;
  double sum = 0;
  for (int i = 0; i < 68; ++i) sum += cv::norm(now[i] - before[i]);
  return sum / 68 / h / dt_s;
}

}  // namespace headcast
