#pragma once
// The three similarity measures of paper section 2.3: PCA score distance, SSIM, and
// LBP histograms (compared after a PCA of their own).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace headcast {

// PCA of row vectors (N samples x D dims), by the N x N Gram matrix (N << D here).
struct PcaModel {
  Eigen::VectorXf mean;        // D
  Eigen::MatrixXf components;  // K x D, orthonormal rows
  Eigen::MatrixXf scores;      // N x K, the training samples' scores

  // Keeps the fewest components that explain `variance_kept` of the variance, at most
  // max_components.
  static PcaModel fit(const Eigen::MatrixXf& samples, double variance_kept, int max_components);
  Eigen::VectorXf project(const Eigen::VectorXf& sample) const;
  // Euclidean distance between the query's score vector and each training sample's.
  std::vector<double> score_distances(const Eigen::VectorXf& sample) const;
};

// Mean SSIM (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 = 0.01, K2 = 0.03,
// dynamic range 255) of two same-size single-channel CV_32F images.
double ssim(const cv::Mat& a, const cv::Mat& b);

// An image with its local statistics (Gaussian-window mean and variance), computed once
// so that comparing a query with many references costs one blur per pair.
struct SsimImage {
  cv::Mat image, mu, sigma2;
  SsimImage() = default;
  explicit SsimImage(const cv::Mat& img);
};

// SSIM of one query against many references.
class SsimQuery {
 public:
  explicit SsimQuery(const cv::Mat& query) : q_(query) {}
  double against(const SsimImage& reference) const;
  double against(const cv::Mat& reference) const { return against(SsimImage(reference)); }

 private:
  SsimImage q_;
};

// Uniform LBP (8 neighbours, radius 1; 58 uniform codes + 1 for all others) histograms
// over a grid of cells, each cell L1-normalised, concatenated: cells_x * cells_y * 59.
Eigen::VectorXf lbp_histograms(const cv::Mat& gray, int cells_x, int cells_y);

}  // namespace headcast
