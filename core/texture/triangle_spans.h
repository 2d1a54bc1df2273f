#pragma once
// Scanline coverage of a 2D triangle on a pixel grid, the one primitive every texture
// pass is built on (chart masks, warps, per-texel view blending).
//
// Coordinates are pixels with the origin at the top-left CORNER of the image, so pixel
// (x, y) has its centre at (x + 0.5, y + 0.5), as in core/render/camera.h. A pixel is
// covered when its centre lies inside the triangle or within kSpanSlack of an edge: the
// slack makes neighbouring triangles overlap by a hair instead of leaving pinholes where
// a centre falls exactly on a shared edge (both triangles then write nearly the same
// value, which is harmless; a gap would be a black texel).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <utility>

namespace headcast {

constexpr float kSpanSlack = 1e-3f;

// Calls span(y, x_begin, x_end) (x_end exclusive, non-empty) for every row of the grid's
// window `clip` (pixels, within the grid) that the triangle covers. Works for either
// orientation.
template <class SpanFn>
void for_each_triangle_span(const cv::Point2f p[3], const cv::Rect& clip, SpanFn&& span) {
  const float ymin = std::min({p[0].y, p[1].y, p[2].y});
  const float ymax = std::max({p[0].y, p[1].y, p[2].y});
  const int y0 = std::max(clip.y, static_cast<int>(std::ceil(ymin - 0.5f - kSpanSlack)));
  const int y1 =
      std::min(clip.y + clip.height - 1, static_cast<int>(std::floor(ymax - 0.5f + kSpanSlack)));
  for (int y = y0; y <= y1; ++y) {
    const float yc = y + 0.5f;
    float xl = INFINITY, xr = -INFINITY;
    for (int e = 0; e < 3; ++e) {
      const cv::Point2f& a = p[e];
      const cv::Point2f& b = p[(e + 1) % 3];
      const float lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
      if (yc < lo - kSpanSlack || yc > hi + kSpanSlack) continue;
      if (hi - lo < 1e-12f) {  // horizontal edge on this row: both ends bound the span
        xl = std::min({xl, a.x, b.x});
        xr = std::max({xr, a.x, b.x});
        continue;
      }
      const float t = std::clamp((yc - a.y) / (b.y - a.y), 0.f, 1.f);
      const float x = a.x + t * (b.x - a.x);
      xl = std::min(xl, x);
      xr = std::max(xr, x);
    }
    if (!(xl <= xr)) continue;
    const int x0 = std::max(clip.x, static_cast<int>(std::ceil(xl - 0.5f - kSpanSlack)));
    const int x1 =
        std::min(clip.x + clip.width - 1, static_cast<int>(std::floor(xr - 0.5f + kSpanSlack)));
    if (x0 <= x1) span(y, x0, x1 + 1);
  }
}

// The same over the whole width x height grid.
template <class SpanFn>
void for_each_triangle_span(const cv::Point2f p[3], int width, int height, SpanFn&& span) {
  for_each_triangle_span(p, cv::Rect(0, 0, width, height), std::forward<SpanFn>(span));
}

}  // namespace headcast
