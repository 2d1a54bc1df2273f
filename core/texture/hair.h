#pragma once
// Hair colour on the scalp (issue 11): where the frontal view shows hair above the
// forehead, the scalp takes the hair's colour with a plain procedural strand pattern
// instead of skin; bald people stay bald.
//
// The evidence is the frontal view: on the fitted mesh (its depth buffer), up from the
// brows, each column of the forehead between the outer brow ends either stays skin up to
// the top of the head (bald there) or meets a run of non-skin pixels (skin_mask.h: the
// view's own cheek-colour model) above which the mesh is mostly not skin up to its top (a
// few dark patches on a bald forehead are not hair); that row is the column's hairline. With a
// hairline in at least `min_columns` of the columns, the hair's colour is the median of the
// non-skin pixels above the hairlines (unless it is the colour of the image's outer frame: then it
// is the wall above a mesh taller than the head), and the hairline's 3D points (the mesh under
// those pixels) give its height at the front of the head. Behind the front the hairline descends
// linearly to the nape (at the height of the nose's base, landmark 34) at the back of the
// head, a plain cap: what a single frontal photo says about the back of the head is
// nothing, and this is the common shape.
//
// Painting (paint_hair): every vertex gets a hair weight (a smoothstep over band_cm above
// its hairline height), interpolated over the triangles of the head tile (tile 1) and of
// the face tile; the head tile takes hair x strands by that weight; the face tile only where
// the photo did not cover it (the skin mask keeps the photo's skin, and hair there was
// rejected into the fill).
#include <opencv2/core.hpp>
#include <vector>

#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;
struct FaceUvLayout;

struct HairEstimate {
  bool found = false;
  cv::Vec3b colour{0, 0, 0};             // BGR, as the frontal view shows it
  float front_y_cm = 0, front_z_cm = 0;  // the hairline at the front (model frame, y up)
  float columns = 0;                     // fraction of the forehead's columns with a hairline
};

// frontal: the frontal view with its camera; mesh: the reconstructed head (model vertices).
HairEstimate estimate_hair(const FaceModel& model, const std::vector<float>& mesh,
                           const TextureView& frontal, const HairParams& params);
// The same with the model's visible surface (visible_triangles, image_band.h) given, as a
// builder that keeps it does, rather than collected again.
HairEstimate estimate_hair(const FaceModel& model, const std::vector<float>& mesh,
                           const TextureView& frontal,
                           const std::vector<int32_t>& visible_triangles, const HairParams& params);

// The same from the view's z-buffer of the visible surface (CV_32F camera z, +inf off the
// head) and its skin mask (skin_mask.h), as the projective texture has made them for that
// view (ViewEvidence): nothing is rendered again. Not found if either is empty or not the
// image's size.
HairEstimate estimate_hair(const TextureView& frontal, const cv::Mat& depth, const cv::Mat& skin,
                           const HairParams& params);

// Per model vertex: 0 (skin) .. 1 (hair) for the estimate; all 0 if !hair.found.
std::vector<float> hair_weights(const FaceModel& model, const std::vector<float>& mesh,
                                const HairEstimate& hair, const HairParams& params);

// The strand pattern: a CV_32F tile of factors around 1 (streaks along v), periodic.
cv::Mat hair_strands(int size, float contrast);

// Paints the hair into the head tile (head_bgr) and the face tile's fill (face_bgr where
// photo_alpha < 255); photo_alpha may be empty (then the face tile is painted by weight).
void paint_hair(const FaceModel& model, const FaceUvLayout& layout,
                const std::vector<float>& weights, const cv::Vec3b& colour, const cv::Mat& strands,
                const cv::Mat& photo_alpha, cv::Mat& face_bgr, cv::Mat& head_bgr);

}  // namespace headcast
