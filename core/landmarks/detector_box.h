#pragma once
// Where dlib's HOG detector puts its box around a face, from the face's 68 points alone:
// square, 1.09 times the points' height, its centre offset from the points' mean by
// (offset_x, offset_y) times its width (measured on dlib's example photos: -0.01, -0.06;
// core/tracking/face_box.h learns the offsets and, with a pose, the size). The shape
// predictor is fitted best in the kind of box it was trained on.
#include <opencv2/core.hpp>

#include "core/model/landmarks2d.h"

namespace headcast {

cv::Rect2f detector_box_from_extent(const Landmarks2d& points, double offset_x = -0.01,
                                    double offset_y = -0.06);

cv::Point2f landmark_mean(const Landmarks2d& points);
// Intersection over union of two boxes (0 when both are empty).
double iou(const cv::Rect2f& a, const cv::Rect2f& b);

}  // namespace headcast
