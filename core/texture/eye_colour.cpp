#include "core/texture/eye_colour.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/landmark_ratios.h"

namespace headcast {
namespace {

struct Pixel {
  float luma;
  cv::Vec3b bgr;
};

cv::Vec3b median_of(std::vector<Pixel>::const_iterator first,
                    std::vector<Pixel>::const_iterator last) {
  cv::Vec3b out;
  std::vector<uint8_t> c;
  for (int k = 0; k < 3; ++k) {
    c.clear();
    for (auto it = first; it != last; ++it) c.push_back(it->bgr[k]);
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    out[k] = c[c.size() / 2];
  }
  return out;
}

float luma_of(const cv::Vec3b& p) { return 0.114f * p[0] + 0.587f * p[1] + 0.299f * p[2]; }

}  // namespace

std::optional<EyeColourEstimate> estimate_eye_colours(const cv::Mat& image, const Landmarks2d& lm,
                                                      const EyeColourParams& p) {
  if (image.type() != CV_8UC3 || image.empty())
    throw Error("eye colour: the view is not an 8-bit BGR image");
  // Closed eyes show lid, not iris: the eye aspect ratio, as the frame selector measures it.
  if (!(eye_aspect_ratio(lm) >= p.min_open_ratio)) return std::nullopt;
  cv::Mat mask(image.size(), CV_8U, cv::Scalar(0));
  for (int first : {36, 42}) {
    cv::Point2f centre(0, 0);
    for (int i = 0; i < 6; ++i) centre += lm[first + i] / 6.f;
    std::vector<cv::Point> polygon;
    for (int i = 0; i < 6; ++i) {
      const cv::Point2f q = centre + (lm[first + i] - centre) * (1.f - p.shrink);
      if (!std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
      polygon.push_back(cv::Point(cvRound(q.x * 16), cvRound(q.y * 16)));
    }
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(255), cv::LINE_8,
                 4);
  }
  std::vector<Pixel> pixels;
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    const cv::Vec3b* c = image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < image.cols; ++x)
      if (m[x]) pixels.push_back({luma_of(c[x]), c[x]});
  }
  if (static_cast<int>(pixels.size()) < p.min_pixels) return std::nullopt;
  std::sort(pixels.begin(), pixels.end(),
            [](const Pixel& a, const Pixel& b) { return a.luma < b.luma; });
  const auto at = [&](float rank) {
    return pixels.begin() +
           std::clamp<long>(static_cast<long>(rank * pixels.size()), 0, pixels.size() - 1);
  };
  EyeColourEstimate out;
  out.pixels = static_cast<int>(pixels.size());
  out.iris = median_of(at(p.iris_from), std::max(at(p.iris_to), at(p.iris_from) + 1));
  const cv::Vec3b sclera =
      median_of(at(p.sclera_from), std::max(at(p.sclera_to), at(p.sclera_from) + 1));
  const float hi = std::max({sclera[0], sclera[1], sclera[2]}),
              lo = std::min({sclera[0], sclera[1], sclera[2]});
  if (luma_of(sclera) >= p.min_sclera_contrast * std::max(1.f, luma_of(out.iris)) && hi > 0 &&
      (hi - lo) / hi <= p.max_sclera_chroma)
    out.sclera = sclera;
  return out;
}

}  // namespace headcast
