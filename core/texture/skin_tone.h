#pragma once
// The person's skin tone and moving the average texture onto it (paper 2.6: "median face
// colour from the face area"; "shift the average texture's colours to the median skin
// tone").
//
// The shift is a per-channel gain in linear light (a von Kries adaptation), applied as
// three 256-entry lookup tables on the sRGB values. Why not an offset in Lab: the gain
// keeps the texture's relative contrast (brows stay as much darker than the skin as
// before, whatever the tone), and because each channel's map is monotone it moves each
// channel's median exactly onto the target (up to rounding), which an offset in Lab
// followed by the round trip to sRGB does not guarantee; it also costs ~2 ms on a
// 2048 x 2048 texture, where the Lab round trip costs ~60 ms.
#include <opencv2/core.hpp>

#include "core/shape/face_regions.h"

namespace headcast {

// The face's skin: inside the hull of the 68 landmarks, without the eyes, brows, mouth
// and nostrils (each grown by a margin relative to the face's size so that their rims
// do not leak in). CV_8U, 255 = skin.
cv::Mat face_skin_mask(cv::Size size, const Landmarks2d& landmarks);

// Per-channel median of the BGR pixels where mask != 0. Throws Error if the mask
// selects fewer than min_pixels pixels.
cv::Vec3b median_bgr(const cv::Mat& bgr, const cv::Mat& mask, int min_pixels = 50);

// 1x256 CV_8UC3 table for cv::LUT taking `from` (per channel) to `to`.
cv::Mat tone_shift_lut(const cv::Vec3b& from, const cv::Vec3b& to);

}  // namespace headcast
