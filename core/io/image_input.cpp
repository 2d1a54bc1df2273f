#include "core/io/image_input.h"

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"

namespace headcast {

cv::Mat read_image_or_throw(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw Error("image not found: " + path);
  if (fs::is_directory(st)) throw Error("not an image file (a directory): " + path);
  // imread gives the same empty Mat for every failure, so the causes are told apart first.
  if (!std::ifstream(path, std::ios::binary)) throw Error("cannot open image file: " + path);
  if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0)
    throw Error("image file is empty (0 bytes): " + path);
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    // Some decoders throw on truncated data instead of returning an empty Mat.
  }
  if (image.empty()) throw Error("not a readable image (unknown format or corrupt): " + path);
  return image;
}

}  // namespace headcast
