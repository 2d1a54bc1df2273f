#include "core/texture/seam_score.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace headcast {
namespace {

constexpr double kPi = 3.14159265358979323846;

double deg(double rad) { return rad * 180.0 / kPi; }
double rad(double d) { return d * kPi / 180.0; }

double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// CIE L*a*b* (D65) of an sRGB colour.
cv::Vec3d lab_of(const cv::Vec3b& bgr) {
  const double r = srgb_to_linear(bgr[2] / 255.0), g = srgb_to_linear(bgr[1] / 255.0),
               b = srgb_to_linear(bgr[0] / 255.0);
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  auto f = [](double t) {
    return t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116;
  };
  return {116 * f(y) - 16, 500 * (f(x) - f(y)), 200 * (f(y) - f(z))};
}

}  // namespace

double ciede2000(const cv::Vec3b& bgr1, const cv::Vec3b& bgr2) {
  return ciede2000_lab(lab_of(bgr1), lab_of(bgr2));
}

double ciede2000_lab(const cv::Vec3d& p, const cv::Vec3d& q) {
  const double L1 = p[0], a1 = p[1], b1 = p[2], L2 = q[0], a2 = q[1], b2 = q[2];
  const double C1 = std::hypot(a1, b1), C2 = std::hypot(a2, b2);
  const double Cm7 = std::pow((C1 + C2) / 2, 7);
  const double G = 0.5 * (1 - std::sqrt(Cm7 / (Cm7 + std::pow(25.0, 7))));
  const double a1p = (1 + G) * a1, a2p = (1 + G) * a2;
  const double C1p = std::hypot(a1p, b1), C2p = std::hypot(a2p, b2);
  auto hue = [](double b, double a) {
    if (a == 0 && b == 0) return 0.0;
    const double h = deg(std::atan2(b, a));
    return h < 0 ? h + 360 : h;
  };
  const double h1p = hue(b1, a1p), h2p = hue(b2, a2p);
  const double dLp = L2 - L1, dCp = C2p - C1p;
  double dhp = 0;
  if (C1p * C2p != 0) {
    dhp = h2p - h1p;
    if (dhp > 180) dhp -= 360;
    if (dhp < -180) dhp += 360;
  }
  const double dHp = 2 * std::sqrt(C1p * C2p) * std::sin(rad(dhp / 2));
  const double Lpm = (L1 + L2) / 2, Cpm = (C1p + C2p) / 2;
  double hpm = h1p + h2p;
  if (C1p * C2p != 0) {
    if (std::abs(h1p - h2p) <= 180)
      hpm = (h1p + h2p) / 2;
    else
      hpm = h1p + h2p < 360 ? (h1p + h2p + 360) / 2 : (h1p + h2p - 360) / 2;
  }
  const double T = 1 - 0.17 * std::cos(rad(hpm - 30)) + 0.24 * std::cos(rad(2 * hpm)) +
                   0.32 * std::cos(rad(3 * hpm + 6)) - 0.20 * std::cos(rad(4 * hpm - 63));
  const double dTheta = 30 * std::exp(-std::pow((hpm - 275) / 25, 2));
  const double Cpm7 = std::pow(Cpm, 7);
  const double Rc = 2 * std::sqrt(Cpm7 / (Cpm7 + std::pow(25.0, 7)));
  const double Sl = 1 + 0.015 * std::pow(Lpm - 50, 2) / std::sqrt(20 + std::pow(Lpm - 50, 2));
  const double Sc = 1 + 0.045 * Cpm, Sh = 1 + 0.015 * Cpm * T;
  const double Rt = -std::sin(rad(2 * dTheta)) * Rc;
  return std::sqrt(std::pow(dLp / Sl, 2) + std::pow(dCp / Sc, 2) + std::pow(dHp / Sh, 2) +
                   Rt * (dCp / Sc) * (dHp / Sh));
}

SeamScore seam_score(const cv::Mat& face_bgr, const cv::Mat& photo_alpha, const cv::Mat& chart,
                     double band, double blur_sigma) {
  if (face_bgr.type() != CV_8UC3 || photo_alpha.type() != CV_8U || chart.type() != CV_8U ||
      face_bgr.size() != photo_alpha.size() || face_bgr.size() != chart.size())
    throw Error("seam score: needs a BGR texture and 8-bit alpha and chart masks of its size");
  const double side = face_bgr.cols;
  band *= side;
  const cv::Mat photo = (photo_alpha >= 253) & (chart != 0),
                fill = (photo_alpha <= 2) & (chart != 0);
  // Each side blurred on its own (normalised convolution), so that neither takes colour
  // from the blend band or the other side.
  const double sigma = std::max(0.5, blur_sigma * side);
  auto side_blur = [&](const cv::Mat& mask) {
    cv::Mat tex, w;
    face_bgr.convertTo(tex, CV_32FC3);
    mask.convertTo(w, CV_32F, 1.0 / 255);
    cv::Mat w3;
    cv::merge(std::vector<cv::Mat>{w, w, w}, w3);
    cv::GaussianBlur(tex.mul(w3), tex, cv::Size(), sigma);
    cv::GaussianBlur(w3, w3, cv::Size(), sigma);
    cv::Mat out;
    cv::divide(tex, cv::max(w3, 1e-6), tex);
    tex.convertTo(out, CV_8UC3);
    return out;
  };
  const cv::Mat smooth_photo = side_blur(photo), smooth_fill = side_blur(fill);
  // Distance of every texel to the nearest fill texel inside the chart, and which one it is.
  cv::Mat not_fill(face_bgr.size(), CV_8U, cv::Scalar(255));
  not_fill.setTo(0, fill);
  cv::Mat dist, labels;
  cv::distanceTransform(not_fill, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Label -> the fill texel's position.
  std::vector<cv::Point> fill_at(1);
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* nf = not_fill.ptr<uint8_t>(y);
    const int* lab = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (!nf[x]) {
        if (static_cast<int>(fill_at.size()) <= lab[x]) fill_at.resize(lab[x] + 1);
        fill_at[lab[x]] = {x, y};
      }
  }
  std::vector<double> de;
  for (int y = 0; y < face_bgr.rows; ++y) {
    const uint8_t* ph = photo.ptr<uint8_t>(y);
    const float* d = dist.ptr<float>(y);
    const int* lab = labels.ptr<int>(y);
    for (int x = 0; x < face_bgr.cols; ++x) {
      if (!ph[x] || d[x] > band || lab[x] <= 0 || lab[x] >= static_cast<int>(fill_at.size()))
        continue;
      const cv::Point q = fill_at[lab[x]];
      de.push_back(ciede2000(smooth_photo.at<cv::Vec3b>(y, x), smooth_fill.at<cv::Vec3b>(q)));
    }
  }
  SeamScore out;
  out.pairs = static_cast<int>(de.size());
  if (de.empty()) return out;
  double sum = 0;
  for (double v : de) sum += v;
  out.mean_de = sum / de.size();
  const size_t k = std::min(de.size() - 1, static_cast<size_t>(0.95 * de.size()));
  std::nth_element(de.begin(), de.begin() + k, de.end());
  out.p95_de = de[k];
  return out;
}

}  // namespace headcast
