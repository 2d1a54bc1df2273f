#pragma once
// The inner loop shared by both texture modes: every texel of a set of UV triangles
// gathers colour from the views that see it, weighted, and the weighted mean is written
// out together with the total weight.
//
// Both modes map a texel of one UV triangle into one view by a 3x3 matrix M:
// h = M * (x, y, 1) for the texel centre (x, y), image point = (h0 / h2, h1 / h2).
// The paper's piecewise-affine warp has h2 == 1; the projective mode's h is the texel's
// 3D point in camera coordinates scaled by the intrinsics, so h2 is its depth and the
// view's depth buffer decides whether the texel is visible. Per texel that costs three
// additions per view along a scanline, which is what makes 2048 x 2048 affordable.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace headcast {

// One image the texels sample from.
struct BlendSource {
  cv::Mat image;         // CV_8UC3 BGR
  cv::Mat depth;         // CV_32F camera depth per pixel (+inf: empty), or empty: no test
  cv::Mat pixel_weight;  // CV_32F factor 0..1 per pixel (e.g. silhouette falloff), or empty
};

// How one source sees one UV triangle.
struct TriangleSource {
  int source = 0;
  float m[9];       // row-major M, texel (x, y, 1) -> homogeneous image point
  float weight[3];  // raw weight = weight[0] * x + weight[1] * y + weight[2] (affine in the texel)
};

struct BlendTriangle {
  cv::Point2f corners[3];       // texel coordinates
  int first_source = 0, num_sources = 0;  // a range of BlendInput::sources
};

struct BlendInput {
  std::vector<BlendSource> images;
  std::vector<BlendTriangle> triangles;
  std::vector<TriangleSource> sources;
  // A texel at depth h2 is hidden where the view's depth buffer holds d with
  // h2 > d * (1 + depth_tolerance_rel) + depth_tolerance.
  float depth_tolerance = 0.3f, depth_tolerance_rel = 0.005f;
  // Raw weights r become max(0, (r - weight_floor) / (1 - weight_floor)) ^ weight_power
  // (weight_power 1, 2, 3 or 4): the projective mode's cosine ramp.
  float weight_floor = 0.f;
  int weight_power = 1;
  // Blend weight of a source = weight * (weight / best weight at the texel)^sharpness
  // (0..16): 0 is the plain weighted mean, larger lets the best view dominate.
  int sharpness = 0;
  // The best source's weight at which a texel counts as fully seen (coverage 255).
  float saturation = 1.f;
};

// The 3x3 matrix B (row-major) with (b0, b1, b2) = B * (x, y, 1): barycentric
// coordinates of a point in the triangle q. False if the triangle is degenerate.
bool barycentric_matrix(const cv::Point2f q[3], float b[9]);
// Coefficients (a, b, c) of the plane v(x, y) = a x + b y + c through the corner values.
void plane_through(const float bary[9], const float v[3], float out[3]);

// Writes, for every texel of every triangle that some source sees, the blended colour
// into `colour` (CV_8UC3) and its coverage, round(255 * min(1, best weight /
// saturation)) but at least 1, into `coverage` (CV_8U). Both must be allocated with the
// output size; texels no source sees are not written (zero `coverage` beforehand; the
// colour there is whatever it was). `perspective` false skips the divide and the depth
// test (affine maps).
void blend_views(const BlendInput& input, bool perspective, cv::Mat& colour, cv::Mat& coverage);

// blend_views into buffers it allocates (size x size, large_buffers.h) with zero coverage:
// the partial texture both modes end with.
void blend_views_into_new(const BlendInput& input, bool perspective, int size, cv::Mat& colour, cv::Mat& coverage);

}  // namespace headcast
