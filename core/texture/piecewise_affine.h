#pragma once
// Piecewise-affine warps (paper section 2.6): a triangulated point set in one image, the
// same points somewhere else in another, and each triangle's content moved by the affine
// map its three corners define. Points are pixel coordinates with the origin at the
// top-left corner (centres at +0.5).
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace headcast {

// Delaunay triangulation (cv::Subdiv2D) of the points: index triples, counter-clockwise
// in a y-down image (negative signed area in the usual formula, as OpenCV returns them).
// Throws Error if fewer than three distinct points are given.
std::vector<cv::Vec3i> delaunay_triangles(const std::vector<cv::Point2f>& points);

// The 3x3 matrix (row-major, last row 0 0 1) of the affine map taking triangle `to` back
// onto triangle `from` (cv::getAffineTransform): destination pixel -> source pixel.
void inverse_affine(const cv::Point2f from[3], const cv::Point2f to[3], float m[9]);

// dst(q) = src(A_t^-1 q) for q inside triangle t of dst_points, bilinear. Triangles with
// use[t] == 0 are skipped (use may be null). dst is CV_8UC3 of dst_size, mask CV_8U with
// 255 where a triangle was drawn and its source point lies inside src.
void warp_piecewise_affine(const cv::Mat& src, const std::vector<cv::Point2f>& src_points,
                           const std::vector<cv::Point2f>& dst_points,
                           const std::vector<cv::Vec3i>& triangles, cv::Size dst_size, cv::Mat& dst,
                           cv::Mat& mask, const std::vector<uint8_t>* use = nullptr);

}  // namespace headcast
