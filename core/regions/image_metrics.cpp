#include "core/regions/image_metrics.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace headcast {

PcaModel PcaModel::fit(const Eigen::MatrixXf& samples, double variance_kept, int max_components) {
  const int n = static_cast<int>(samples.rows());
  if (n < 2) throw Error("PCA needs at least two samples, got " + std::to_string(n));
  PcaModel m;
  m.mean = samples.colwise().mean().transpose();
  const Eigen::MatrixXd centred = (samples.rowwise() - m.mean.transpose()).cast<double>();
  const Eigen::MatrixXd gram = centred * centred.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const Eigen::VectorXd values = eig.eigenvalues().reverse();  // descending
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  const double total = std::max(values.sum(), 1e-12);
  int k = 0;
  double acc = 0;
  while (k < std::min(n - 1, max_components) && acc < variance_kept * total && values[k] > 1e-9 * total)
    acc += values[k++];
  k = std::max(k, 1);
  Eigen::MatrixXd comps(k, samples.cols());
  for (int i = 0; i < k; ++i)
    comps.row(i) = (centred.transpose() * vectors.col(i)).transpose() / std::sqrt(std::max(values[i], 1e-12));
  m.components = comps.cast<float>();
  m.scores = (centred * comps.transpose()).cast<float>();
  return m;
}

Eigen::VectorXf PcaModel::project(const Eigen::VectorXf& sample) const {
  return components * (sample - mean);
}

std::vector<double> PcaModel::score_distances(const Eigen::VectorXf& sample) const {
  const Eigen::VectorXf s = project(sample);
  std::vector<double> d(static_cast<size_t>(scores.rows()));
  for (int i = 0; i < scores.rows(); ++i) d[i] = (scores.row(i).transpose() - s).norm();
  return d;
}

namespace {
constexpr double kC1 = (0.01 * 255) * (0.01 * 255);
constexpr double kC2 = (0.03 * 255) * (0.03 * 255);

cv::Mat blur(const cv::Mat& m) {
  cv::Mat out;
  cv::GaussianBlur(m, out, cv::Size(11, 11), 1.5, 1.5, cv::BORDER_REPLICATE);
  return out;
}
}  // namespace

SsimImage::SsimImage(const cv::Mat& img) : image(img) {
  mu = blur(image);
  sigma2 = blur(image.mul(image)) - mu.mul(mu);
}

double SsimQuery::against(const SsimImage& reference) const {
  const cv::Mat& ref = reference.image;
  if (ref.size() != q_.image.size() || ref.type() != CV_32F)
    throw Error("SSIM needs two CV_32F images of the same size");
  const cv::Mat& mu_r = reference.mu;
  const cv::Mat& sigma_r = reference.sigma2;
  const cv::Mat& mu_q_ = q_.mu;
  const cv::Mat& sigma_q_ = q_.sigma2;
  const cv::Mat sigma_qr = blur(q_.image.mul(ref)) - mu_q_.mul(mu_r);
  double sum = 0;
  for (int y = 0; y < ref.rows; ++y) {
    const float* mq = mu_q_.ptr<float>(y);
    const float* mr = mu_r.ptr<float>(y);
    const float* sq = sigma_q_.ptr<float>(y);
    const float* sr = sigma_r.ptr<float>(y);
    const float* sqr = sigma_qr.ptr<float>(y);
    for (int x = 0; x < ref.cols; ++x) {
      const double num = (2.0 * mq[x] * mr[x] + kC1) * (2.0 * sqr[x] + kC2);
      const double den = (double(mq[x]) * mq[x] + double(mr[x]) * mr[x] + kC1) * (double(sq[x]) + sr[x] + kC2);
      sum += num / den;
    }
  }
  return sum / (static_cast<double>(ref.rows) * ref.cols);
}

double ssim(const cv::Mat& a, const cv::Mat& b) { return SsimQuery(a).against(b); }

namespace {
// Maps each 8-bit LBP code to its uniform-pattern bin (0..57) or 58 for non-uniform.
std::array<uint8_t, 256> uniform_lbp_table() {
  std::array<uint8_t, 256> t{};
  int next = 0;
  for (int c = 0; c < 256; ++c) {
    int transitions = 0;
    for (int b = 0; b < 8; ++b) transitions += ((c >> b) & 1) != ((c >> ((b + 1) % 8)) & 1);
    t[c] = transitions <= 2 ? static_cast<uint8_t>(next++) : 58;
  }
  return t;
}
}  // namespace

Eigen::VectorXf lbp_histograms(const cv::Mat& gray, int cells_x, int cells_y) {
  static const std::array<uint8_t, 256> table = uniform_lbp_table();
  constexpr int kBins = 59;
  Eigen::VectorXf h = Eigen::VectorXf::Zero(cells_x * cells_y * kBins);
  std::vector<int> cell_count(cells_x * cells_y, 0);
  static const int dx[8] = {-1, 0, 1, 1, 1, 0, -1, -1};
  static const int dy[8] = {-1, -1, -1, 0, 1, 1, 1, 0};
  for (int y = 1; y < gray.rows - 1; ++y) {
    for (int x = 1; x < gray.cols - 1; ++x) {
      const float c = gray.at<float>(y, x);
      int code = 0;
      for (int k = 0; k < 8; ++k) code |= (gray.at<float>(y + dy[k], x + dx[k]) >= c) << k;
      const int cx = std::min(cells_x - 1, x * cells_x / gray.cols);
      const int cy = std::min(cells_y - 1, y * cells_y / gray.rows);
      const int cell = cy * cells_x + cx;
      h[cell * kBins + table[code]] += 1.f;
      ++cell_count[cell];
    }
  }
  for (int cell = 0; cell < cells_x * cells_y; ++cell)
    if (cell_count[cell] > 0) h.segment(cell * kBins, kBins) /= static_cast<float>(cell_count[cell]);
  return h;
}

}  // namespace headcast
