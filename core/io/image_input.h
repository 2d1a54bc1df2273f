#pragma once
// Reading a user's image with an error that says what is wrong with it, shared by the
// commands that take image paths (landmarks, reconstruct).
#include <string>

#include <opencv2/core.hpp>

namespace headcast {

// The image at `path` as 8-bit BGR. Throws Error naming the file if it does not exist,
// is a directory, cannot be opened, is empty (0 bytes or 0 pixels), or is not an image
// format OpenCV can decode.
cv::Mat read_image_or_throw(const std::string& path);

}  // namespace headcast
