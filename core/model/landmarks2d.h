#pragma once
// The 68 iBUG landmarks of a face in an image (pixels), in the order of the model's
// landmark vertices (core/model/mesh_regions.h). One plain type for every layer that
// handles landmarks in 2D: the fit, the region images, the renders and the texture.
#include <array>
#include <opencv2/core.hpp>

namespace headcast {

using Landmarks2d = std::array<cv::Point2f, 68>;

}  // namespace headcast
