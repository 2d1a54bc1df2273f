#include "core/texture/texture_encoding.h"

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"

namespace headcast {

std::vector<uint8_t> encode_texture(const cv::Mat& bgr, bool png, int jpeg_quality) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("texture: only an 8-bit BGR image can be encoded");
  if (!png && (jpeg_quality < 1 || jpeg_quality > 100))
    throw Error("texture: JPEG quality " + std::to_string(jpeg_quality) + " is outside 1..100");
  std::vector<uint8_t> out;
  // OpenCV's JPEG codec on Debian is libjpeg-turbo; fast PNG compression (level 1)
  // because the texture is written once per head and read by engines that do not care.
  const std::vector<int> flags = png ? std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 1}
                                     : std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  if (!cv::imencode(png ? ".png" : ".jpg", bgr, out, flags))
    throw Error(std::string("texture: the ") + (png ? "PNG" : "JPEG") + " encoder failed");
  return out;
}

}  // namespace headcast
