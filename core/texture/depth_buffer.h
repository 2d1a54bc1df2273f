#pragma once
// A depth-only z-buffer: what core/render's render_mesh computes in its first pass (same
// projection, pixel centres, back-face culling and perspective-correct depth; the two
// agree to float rounding except for a few pixels exactly on triangle edges, which
// tests/core/texture checks), without the shading pass, into the caller's buffer, and along
// exact spans. The projective texture needs one per view: render_mesh takes ~15 ms of
// CPU for a 640x480 view of the head, this ~3 ms.
#include <opencv2/core.hpp>

#include "core/render/camera.h"
#include "core/render/rasterizer.h"

namespace headcast {

// depth: CV_32F camera z (cm), +inf where no triangle is; (re)allocated to the camera's
// size only if it is not that already.
void render_depth(const MeshView& mesh, const Camera& camera, cv::Mat& depth);

// The same, but only the pixels inside `window` are rendered (the rest stay +inf): the
// passes that read the z-buffer only inside the face's landmark hull skip the triangles of
// the scalp, ears and neck, about half of the head's front faces.
void render_depth(const MeshView& mesh, const Camera& camera, const cv::Rect& window,
                  cv::Mat& depth);

// 255 where a pixel of `window` lies inside the head's silhouette in `depth` (a z-buffer of
// render_depth) by at least the reach of the erosion (cv::erode with kernel, iterations
// times), 0 elsewhere; of depth's size. Where a blur or a filter of that reach reads the
// head alone: the passes that sample views keep clear of the background with it. At the
// window's edge the erosion reads beyond it as head (OpenCV's border), so a caller's window
// must reach past what it samples by the erosion's reach. An empty kernel is OpenCV's 3 x 3
// square.
cv::Mat inside_silhouette(const cv::Mat& depth, const cv::Rect& window, const cv::Mat& kernel,
                          int iterations = 1);

}  // namespace headcast
