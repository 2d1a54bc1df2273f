#pragma once
// The rotated square region of interest that MediaPipe's face landmark network is run on,
// and the affine maps between it and the network's input. Pixels are corner-origin
// (landmark_detector.h).
#include <opencv2/core.hpp>

namespace headcast {

struct FaceRoi {
  cv::Point2f centre;  // image pixels
  float size = 0;      // side of the square, image pixels
  float rotation = 0;  // radians; the face's "up" is rotated by this from the image's -y
                       // (positive: counter-clockwise in the image)

  // 2x3 map from image pixels to the input pixels of a side x side crop (the ROI's top
  // left corner to (0, 0), its right edge along +x).
  cv::Matx23d image_to_crop(int side) const;
  cv::Matx23d crop_to_image(int side) const;
  // The crop itself (pixels outside the image are black, as MediaPipe pads them).
  cv::Mat crop(const cv::Mat& bgr, int side) const;
  // Axis-aligned bounding box of the rotated square.
  cv::Rect2f bounds() const;
};

// MediaPipe's ROI from two points that should be level in an upright face (the eyes): the
// rotation puts the line from `right` (subject's right eye, image left) to `left`
// horizontal.
float roll_from_eyes(const cv::Point2f& right, const cv::Point2f& left);

}  // namespace headcast
