#pragma once
// The face texture (UV tile 0, the "skin" material) of the ICT model seen as a square
// image: which model triangles are drawn into it and where, where the 68 landmarks sit
// in it, and which texels belong to the face chart at all.
//
// Texel coordinates: a model UV (u, v) in tile 0 (OBJ convention, v up) is the point
// (u * size, (1 - v) * size) of a size x size image stored top row first, origin at the
// top-left corner (texel centres at +0.5): the convention of core/render/rasterizer.cpp's
// texture lookup, so what we write is what the renderer and the GLB export read.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/model/landmarks2d.h"

namespace headcast {

class FaceModel;

inline cv::Point2f uv_to_texel(float u, float v, int size) {
  return {u * static_cast<float>(size), (1.f - v) * static_cast<float>(size)};
}

struct FaceUvLayout {
  int size = 0;
  // The face sub-geometry's triangles (model triangle indices) and their three texel
  // corners each (3 per triangle, same order as the triangle's vertices).
  std::vector<int> triangles;
  std::vector<cv::Point2f> corners;
  // Model vertex -> one of its tile-0 uv indices, -1 for vertices off the face. (A few
  // face vertices sit on the seam between the face's two charts and have two; any one
  // is a valid place for a landmark.)
  std::vector<int32_t> vertex_uv;
  // Texel positions of the 68 landmark vertices (FaceModel::landmark_vertices()).
  Landmarks2d landmarks;
  // CV_8U: 255 where a face triangle covers the texel centre.
  cv::Mat chart;
  // CV_8U: 255 for texels outside the chart that connect to the tile's border (the area
  // beyond the head border), as opposed to holes inside the face (mouth, eye slits).
  cv::Mat outside;
};

// Throws Error if size is not in 16..8192 or a landmark vertex has no tile-0 UV.
FaceUvLayout face_uv_layout(const FaceModel& model, int size);

}  // namespace headcast
