#include "core/landmarks/blazeface.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/common/paths.h"
#include "core/landmarks/detector_box.h"
#include "core/landmarks/onnx_net.h"

namespace headcast {
namespace {

constexpr float kNmsIou = 0.3f;

}  // namespace

BlazeFace::BlazeFace(const std::string& model_path)
    : net_(load_onnx_net(
          model_path.empty() ? data_path("mediapipe/face_detection_short_range.onnx") : model_path,
          "BlazeFace face detector")) {}

const std::vector<cv::Point2f>& BlazeFace::anchors() {
  // MediaPipe's SsdAnchorsCalculator for this model: 4 layers with strides 8, 16, 16, 16,
  // two anchors per layer and location (aspect ratio 1 and the interpolated scale), and
  // layers of equal stride merged: a 16x16 grid with 2 anchors per cell, then an 8x8 grid
  // with 6. With fixed_anchor_size every anchor is 1x1, so only the centres matter.
  static const std::vector<cv::Point2f> a = [] {
    std::vector<cv::Point2f> out;
    const std::pair<int, int> grids[] = {{16, 2}, {8, 6}};
    for (const auto& [n, per_cell] : grids)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          for (int k = 0; k < per_cell; ++k) out.emplace_back((x + 0.5f) / n, (y + 0.5f) / n);
    return out;
  }();
  return a;
}

void BlazeFace::run(const cv::Mat& bgr128, cv::Mat& regressors, cv::Mat& logits) {
  if (bgr128.size() != cv::Size(kInputSize, kInputSize) || bgr128.type() != CV_8UC3)
    throw Error("BlazeFace needs a 128x128 8-bit BGR input");
  // RGB in [-1, 1].
  net_.setInput(cv::dnn::blobFromImage(bgr128, 1 / 127.5, {}, cv::Scalar::all(127.5), true, false));
  std::vector<cv::Mat> outs;
  net_.forward(outs, std::vector<std::string>{"regressors", "classificators"});
  regressors = outs[0].reshape(1, kAnchors).clone();
  logits = outs[1].reshape(1, kAnchors).clone();
}

std::vector<FaceDetection> BlazeFace::detect(const cv::Mat& bgr, float min_score) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("BlazeFace needs an 8-bit BGR image");
  const int side = std::max(bgr.cols, bgr.rows);
  const cv::Point2f offset((side - bgr.cols) / 2.0f, (side - bgr.rows) / 2.0f);
  // Letterbox: scale and pad in one affine warp.
  const double s = double(kInputSize) / side;
  const cv::Matx23d m(s, 0, s * offset.x, 0, s, s * offset.y);
  cv::Mat input;
  cv::warpAffine(bgr, input, cv::Mat(m), {kInputSize, kInputSize}, cv::INTER_AREA,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::Mat reg, logits;
  run(input, reg, logits);

  const float min_logit = std::log(min_score / (1 - min_score));
  const auto& anc = anchors();
  // To image pixels: normalised letterbox coordinates * side - offset.
  auto to_image = [&](float nx, float ny) {
    return cv::Point2f(nx * side - offset.x, ny * side - offset.y);
  };
  std::vector<FaceDetection> cands;
  for (int i = 0; i < kAnchors; ++i) {
    const float logit = logits.at<float>(i);
    if (!(logit >= min_logit)) continue;
    const float* r = reg.ptr<float>(i);
    const float cx = r[0] / kInputSize + anc[i].x, cy = r[1] / kInputSize + anc[i].y;
    const float w = r[2] / kInputSize, h = r[3] / kInputSize;
    FaceDetection d;
    const cv::Point2f tl = to_image(cx - w / 2, cy - h / 2);
    d.box = {tl.x, tl.y, w * side, h * side};
    for (int k = 0; k < 6; ++k)
      d.keypoints[k] =
          to_image(r[4 + 2 * k] / kInputSize + anc[i].x, r[5 + 2 * k] / kInputSize + anc[i].y);
    d.score = 1 / (1 + std::exp(-std::clamp(logit, -100.f, 100.f)));
    cands.push_back(d);
  }
  std::sort(cands.begin(), cands.end(),
            [](const FaceDetection& a, const FaceDetection& b) { return a.score > b.score; });
  // Weighted NMS (MediaPipe's WEIGHTED): each kept face is the score-weighted mean of the
  // candidates that overlap the best one.
  std::vector<FaceDetection> out;
  std::vector<bool> used(cands.size(), false);
  for (size_t i = 0; i < cands.size(); ++i) {
    if (used[i]) continue;
    FaceDetection merged{};
    float wsum = 0;
    cv::Point2f tl(0, 0), br(0, 0);
    for (size_t j = i; j < cands.size(); ++j) {
      if (used[j] || iou(cands[i].box, cands[j].box) < kNmsIou) continue;
      used[j] = true;
      const float w = cands[j].score;
      wsum += w;
      tl += w * cands[j].box.tl();
      br += w * cands[j].box.br();
      for (int k = 0; k < 6; ++k) merged.keypoints[k] += w * cands[j].keypoints[k];
    }
    tl /= wsum;
    br /= wsum;
    for (auto& k : merged.keypoints) k /= wsum;
    merged.box = cv::Rect2f(tl, br);
    merged.score = cands[i].score;
    out.push_back(merged);
  }
  return out;
}

}  // namespace headcast
