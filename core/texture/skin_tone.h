#pragma once
// The person's skin tone and moving the average texture onto it (paper 2.6: "median face
// colour from the face area"; "shift the average texture's colours to the median skin
// tone").
//
// The shift is a per-channel gain on the sRGB values, target / median. Over the sRGB
// curve's power-law part (all but the darkest few percent of values) a gain on the
// encoded values is a gain in linear light too, so this is a von Kries adaptation: the
// colour of the light and the albedo change, the texture's relative contrast does not
// (brows stay as much darker than the skin as before, whatever the tone). Each channel's
// map is monotone, so it moves each channel's median exactly onto the target (up to
// rounding), which an offset in Lab followed by the round trip to sRGB does not
// guarantee. And it is cheap: fixed-point multiplies that vectorise, ~2 ms on a
// 2048 x 2048 texture, where the Lab round trip costs ~60 ms.
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>

#include "core/model/landmarks2d.h"

namespace headcast {

// The face's skin: inside the hull of the 68 landmarks, without the eyes, brows, mouth
// and nostrils (each grown by a margin relative to the face's size so that their rims
// do not leak in). CV_8U, 255 = skin.
cv::Mat face_skin_mask(cv::Size size, const Landmarks2d& landmarks);

// Per-channel median of the BGR pixels where mask != 0. Throws Error if the mask
// selects fewer than min_pixels pixels.
cv::Vec3b median_bgr(const cv::Mat& bgr, const cv::Mat& mask, int min_pixels = 50);

// v -> min(255, floor(v * gain / 256)) per channel, gain = ceil(256 * to / from): 16-bit
// arithmetic (SSE2), and exactly `to` at `from` (rounding the gain up makes the floor land
// on it).
struct ToneShift {
  uint16_t gain[3] = {256, 256, 256};
  uint8_t apply(uint8_t v, int channel) const {
    return static_cast<uint8_t>(std::min<uint32_t>(255u, (uint32_t{v} * gain[channel]) >> 8));
  }
  cv::Vec3b apply(const cv::Vec3b& bgr) const { return {apply(bgr[0], 0), apply(bgr[1], 1), apply(bgr[2], 2)}; }
  void apply(const cv::Mat& bgr, cv::Mat& out) const;  // CV_8UC3
};

// The shift taking `from` to `to` (a black channel of `from` counts as one level).
ToneShift tone_shift(const cv::Vec3b& from, const cv::Vec3b& to);

}  // namespace headcast
