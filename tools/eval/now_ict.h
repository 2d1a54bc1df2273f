#pragma once
// The ICT head (core/model/face_model.h: centimetres, V*3 floats) as the predicted
// surface of the NoW-style shape error (tools/eval/now_error.h), which works in mm.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "tools/eval/closest_point.h"

namespace headcast {
class FaceModel;
}

namespace headcast::eval {

// V*3 floats in cm -> V points in mm. Throws headcast::Error if the size is not a
// multiple of 3.
std::vector<Eigen::Vector3d> ict_vertices_mm(const std::vector<float>& vertices_cm);

// The model's triangles t with triangle_mask[t] != 0 (an empty mask keeps all; e.g.
// visible_surface_mask from core/render/head_render.h) over vertices_cm in mm.
// Throws headcast::Error if the vertex count or the mask size does not match the model.
TriangleMesh ict_surface_mm(const FaceModel& model, const std::vector<float>& vertices_cm,
                            const std::vector<uint8_t>& triangle_mask = {});

// The 7 NoW landmarks (kNowLandmarkIbug order) of an ICT head given in mm.
std::vector<Eigen::Vector3d> now_landmark_points(const FaceModel& model,
                                                 const std::vector<Eigen::Vector3d>& vertices_mm);

}  // namespace headcast::eval
