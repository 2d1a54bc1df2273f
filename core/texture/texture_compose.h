#pragma once
// Merging a partial texture (what the photos show) with the shifted average texture
// (paper 2.6: "blend only at its edges and black holes"). The partial texture's own
// coverage says how well the photos see each texel; on top of that the covered area is
// feathered with a distance transform, so photo content fades out over a band instead
// of stopping at a hard, visible edge.
#include <opencv2/core.hpp>

namespace headcast {

// 0..1 (CV_32F, the size divided by downscale, rounded up): 0 in every coarse cell
// that holds a texel with coverage 0 (unless `ignore` is non-zero there: texels no
// triangle draws, such as the face chart's mouth and eye holes, where a ramp would only
// wash out the lips and lids) and in the cells next to those, rising to 1 over
// feather_px texels inwards. The distance transform runs on the coarse grid: at
// 2048 x 2048 it costs ~170 ms, on a grid 8 times coarser ~3 ms, and the ramp is smooth
// either way. ignore may be empty; scratch is a full-size work buffer (reused if it fits).
cv::Mat coarse_feather(const cv::Mat& coverage, const cv::Mat& ignore, float feather_px, int downscale,
                       cv::Mat& scratch);

// In place: texture = f + a * (texture - f), with f = lut(average) (cv::LUT table,
// 1x256 CV_8UC3) and a = coverage / 255 * ramp (the coarse ramp scaled up bilinearly).
// texture's value is not read where coverage is 0. scratch: as for coarse_feather.
void compose_texture(cv::Mat& texture, const cv::Mat& coverage, const cv::Mat& coarse_ramp,
                     const cv::Mat& average, const cv::Mat& lut, cv::Mat& scratch);

}  // namespace headcast
