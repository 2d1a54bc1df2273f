#pragma once
// Encoded texture files for the exporters (ExportTexture in core/io/mesh_export.h).
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace headcast {

// PNG (lossless, ~3x larger) or JPEG of an 8-bit BGR image. Throws Error if the image
// is empty or not 8-bit BGR, or jpeg_quality is outside 1..100.
std::vector<uint8_t> encode_texture(const cv::Mat& bgr, bool png, int jpeg_quality = 90);

// "image/png" or "image/jpeg", matching encode_texture.
inline std::string texture_mime(bool png) { return png ? "image/png" : "image/jpeg"; }

}  // namespace headcast
