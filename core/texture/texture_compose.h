#pragma once
// Merging a partial texture (what the photos show) with the shifted average texture
// (paper 2.6: "blend only at its edges and black holes"). The partial texture's own
// coverage says how well the photos see each texel; on top of that the covered area is
// feathered with a distance transform, so photo content fades out over a band instead
// of stopping at a hard, visible edge.
#include <opencv2/core.hpp>

#include "core/texture/skin_tone.h"

namespace headcast {

// 0..1 (CV_32F, the size divided by downscale, rounded up): 0 in every coarse cell
// that holds a texel with coverage 0 (unless `ignore` is non-zero there: texels no
// triangle draws, such as the face chart's mouth and eye holes, where a ramp would only
// wash out the lips and lids) and in the cells next to those, rising to 1 over
// feather_px texels inwards. The distance transform runs on the coarse grid: at
// 2048 x 2048 it costs ~170 ms, on a grid 8 times coarser ~3 ms, and the ramp is smooth
// either way. ignore may be empty; scratch is a full-size work buffer (reused if it fits).
// With `outside` (CV_8U, any size: scaled to the grid; non-zero beyond the head border),
// gaps that do not reach it (enclosed by covered texels) ramp over inner_feather_px instead.
cv::Mat coarse_feather(const cv::Mat& coverage, const cv::Mat& ignore, float feather_px, int downscale,
                       cv::Mat& scratch, const cv::Mat& outside = cv::Mat(), float inner_feather_px = 0.f);

// alpha (CV_8U, coverage's size) = coverage * ramp, the coarse ramp scaled up bilinearly.
void blend_alpha(const cv::Mat& coverage, const cv::Mat& coarse_ramp, cv::Mat& alpha);

// In place: texture = f + alpha / 255 * (texture - f), with f = tone(average).
// texture's value does not matter where alpha is 0.
void compose_texture(cv::Mat& texture, const cv::Mat& alpha, const cv::Mat& average, const ToneShift& tone);

}  // namespace headcast
