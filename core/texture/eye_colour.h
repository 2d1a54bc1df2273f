#pragma once
// The person's eye colours from the frontal view, for the eyeball texture
// (make_eye_texture, skin_texture.h): the iris's and the sclera's colour as the photo shows
// them, so the eyes carry the same baked light as the skin texture around them, and the
// avatar has the person's own eye colour rather than a brown default.
//
// Inside each eye's lid polygon (landmarks 37-42 and 43-48, shrunk towards its centre so
// that the lid margins and lashes stay out), the pixels are ranked by brightness: the
// darkest are pupil and lash shadow, the brightest sclera and highlights. The iris is the
// median colour of the band between (luma ranks iris_from..iris_to); the sclera that of
// the band above sclera_from, used only where it is clearly brighter than the iris and
// nearly grey (otherwise the lids are almost closed, or the eye is in deep shadow, and the
// default stays).
#include <opencv2/core.hpp>
#include <optional>

#include "core/model/landmarks2d.h"

namespace headcast {

struct EyeColourParams {
  float shrink = 0.15f;                     // the lid polygon towards its centroid
  float iris_from = 0.15f, iris_to = 0.5f;  // luma ranks (0 darkest, 1 brightest)
  float sclera_from = 0.8f, sclera_to = 0.95f;
  float min_open_ratio = 0.15f;      // eye aspect ratio below: closed (a blink)
  int min_pixels = 40;               // both eyes together; fewer: eyes closed
  float min_sclera_contrast = 1.4f;  // sclera luma over the iris's
  float max_sclera_chroma = 0.25f;   // (max - min) / max of its channels
};

struct EyeColourEstimate {
  cv::Vec3b iris;
  std::optional<cv::Vec3b> sclera;
  int pixels = 0;  // inside the shrunk lid polygons
};

// nullopt where the eyes are closed (eye aspect ratio) or show fewer than min_pixels pixels
// (tiny, off the image), or a lid landmark is not finite.
// image: CV_8UC3 BGR.
std::optional<EyeColourEstimate> estimate_eye_colours(const cv::Mat& image,
                                                      const Landmarks2d& landmarks,
                                                      const EyeColourParams& params = {});

}  // namespace headcast
