#pragma once
// Image and landmark measurements behind the frame selector's score (frame_selector.h).
// Each is a plain number; the selector maps them to [0, 1] factors.
#include <array>

#include <opencv2/core.hpp>

#include "core/model/landmark_ratios.h"  // eye_aspect_ratio, mouth_aspect_ratio

namespace headcast {

// 100 * var(Laplacian) / var(intensity) of the face box, grey, resized to 96x96 px:
// dividing by the intensity variance keeps a dim or low-contrast scene from counting as
// blurred, and the fixed size keeps a large face from counting as blurred because its
// edges spread over more pixels. Measured on faces of dlib's example photos: sharp 7-65
// (mostly 10-45), after a Gaussian blur of sigma 1 px 2-20, of sigma 2 px 1-12; the grey
// head renders 20-36. 0 where the box is outside the image or flat.
double face_sharpness(const cv::Mat& image, const cv::Rect2f& box);

// eye_aspect_ratio() and mouth_aspect_ratio(): core/model/landmark_ratios.h.

// The face's height in pixels: the landmarks' vertical extent (brows to chin), which
// does not shrink as the head turns.
double face_height(const std::array<cv::Point2f, 68>& points);

// Mean landmark displacement between two frames in face heights per second.
double landmark_speed(const std::array<cv::Point2f, 68>& now,
                      const std::array<cv::Point2f, 68>& before, double dt_s);

}  // namespace headcast
