#pragma once
// Loads one of the project's ONNX networks with OpenCV DNN, single-threaded by default
// (the tracker runs one stream per thread) and with a clear error for a missing or
// unreadable file.
#include <string>

#include <opencv2/dnn.hpp>

namespace headcast {

// `what` names the network in error messages ("BlazeFace face detector").
cv::dnn::Net load_onnx_net(const std::string& path, const std::string& what);

}  // namespace headcast
