#pragma once
// Appearance consistency between consecutive frames: the shape predictor always returns a
// face-shaped set of points, even inside a box of bare wall, and the pose solver fits
// those as well as real ones. What gives a lost face away is that the pixels under the
// box stopped looking like the face of the previous frame. A small grey patch of the box,
// normalised for brightness and contrast, compared by normalised cross-correlation, tells
// that apart at a negligible cost (a 24x24 resize).
#include <opencv2/core.hpp>

namespace headcast {

constexpr int kFacePatchSize = 24;

// The box's pixels (clipped to the image) as a kFacePatchSize^2 CV_32F patch with zero
// mean and unit norm; all zeros where the box is outside the image or flat.
cv::Mat face_patch(const cv::Mat& bgr_or_gray, const cv::Rect2f& box);

// Normalised cross-correlation of two face_patch() results, in [-1, 1]; 0 if either is flat.
double patch_similarity(const cv::Mat& a, const cv::Mat& b);

}  // namespace headcast
