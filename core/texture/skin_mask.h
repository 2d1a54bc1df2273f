#pragma once
// Which pixels of a view show the person's skin (issue 11: hair, background and collars
// must not be painted onto the forehead and neck).
//
//   * inside the hull of the 68 landmarks everything counts (brows, lids and lips belong
//     in the face texture), except clipped highlights;
//   * outside it (forehead, temples, jaw, neck: where hair, background and clothing show),
//     a pixel counts if it is on the fitted mesh (the view's z-buffer) and its colour fits
//     a skin model learnt from the view's own cheeks and nose (face_skin_mask: the hull
//     without eyes, brows, mouth and nostrils): Mahalanobis distance of (Cr, Cb) within
//     max_chroma_sigma, luma within [min_luma, max_luma] times the median, not clipped.
#include <opencv2/core.hpp>

#include "core/texture/texture_types.h"

namespace headcast {

// SkinMaskParams: texture_types.h (part of ProjectiveParams).

// CV_8U, 255 = skin. depth: the view's z-buffer of the mesh (CV_32F, +inf off the mesh),
// or empty to skip that test. Throws Error if the image is not 8-bit BGR or its cheeks
// have too few pixels to learn from.
cv::Mat skin_mask(const TextureView& view, const cv::Mat& depth, const SkinMaskParams& params = {});

}  // namespace headcast
