#pragma once
// Region images of a face (paper sections 2.2-2.3): the face is aligned to a canonical
// frame by a 2D similarity on its landmarks (removing roll, scale and position: "align a
// slightly tilted face to frontal", "normalise the landmark coordinates"), converted to
// grey, and cut into the four regions. Database renders and query photos go through the
// very same code, so their region images are comparable pixel for pixel.
#include <array>
#include <opencv2/core.hpp>

#include "core/model/landmarks2d.h"
#include "core/model/mesh_regions.h"

namespace headcast {

struct RegionImageParams {
  // Side of the canonical face image in pixels; the 68 template landmarks span 80% of it.
  int canonical_size = 160;
  // Output size of each region image (width x height), in Region order rest, nose, eyes,
  // mouth. Defaults keep about one output pixel per canonical pixel for the features and
  // shrink the whole face ("rest") to 48x56, where only its layout matters.
  cv::Size sizes[kNumRegions] = {{48, 56}, {40, 48}, {96, 32}, {64, 32}};
  // Margin around each feature's landmark box, as a fraction of canonical_size. 0.10 gave
  // the lowest error on held-out heads of {0.02, 0.05, 0.10, 0.15, 0.20} (tools/shape_sweep,
  // docs/EVALUATION.md): the context around a feature (cheeks beside the nose, the skin
  // around the lips) carries shape information too.
  float margin = 0.10f;
  // Photometric normalisation of every region image: mean and standard deviation of
  // the grey values (inside the face mask for "rest"), so that overall brightness and
  // contrast (lighting, skin tone, render vs photo) do not dominate the comparison.
  float normalised_mean = 128.f, normalised_std = 40.f;
};

struct CanonicalFace {
  Landmarks2d landmarks;         // template landmark positions in the canonical image
  cv::Rect2f rects[kNumRegions]; // region rectangles in the canonical image
  int size = 160;
};

// The template from a reference face's landmarks (e.g. the mean head rendered by the
// database camera): centred and scaled so the landmarks span 80% of canonical_size.
CanonicalFace make_canonical_face(const Landmarks2d& reference, const RegionImageParams& params);

// Least-squares 2D similarity (Umeyama) taking `from` onto `to` over landmarks 18..68
// (the jaw line is left out: detectors place it least reliably).
cv::Matx23d similarity_transform(const Landmarks2d& from, const Landmarks2d& to);

struct RegionImages {
  cv::Mat images[kNumRegions];  // CV_32F grey, RegionImageParams::sizes
  Landmarks2d canonical_landmarks;
};

RegionImages extract_region_images(const cv::Mat& image, const Landmarks2d& landmarks,
                                   const CanonicalFace& canonical, const RegionImageParams& params);

}  // namespace headcast
