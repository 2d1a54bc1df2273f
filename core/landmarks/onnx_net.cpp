#include "core/landmarks/onnx_net.h"

#include <filesystem>

#include "core/common/error.h"

namespace headcast {

cv::dnn::Net load_onnx_net(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(what + " model not found: " + path + " (see data/mediapipe/README.md)");
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception&) {
    throw Error(what + " model is corrupt or not ONNX: " + path);
  }
  if (net.empty()) throw Error(what + " model is empty: " + path);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

}  // namespace headcast
