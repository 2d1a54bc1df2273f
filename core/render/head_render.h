#pragma once
// Rendering a head of the model's topology as the database does (paper 2.1.1: frontal,
// perspective camera, five directional lights aimed at the centre of the head), with
// the 68 landmarks projected exactly. Also used for self-retrieval tests and synthetic
// test subjects, with other cameras and rotations.
#include <vector>

#include "core/model/landmarks2d.h"
#include "core/render/rasterizer.h"

namespace headcast {

class FaceModel;

struct HeadRenderSetup {
  int width = 320, height = 320;
  double horizontal_fov_deg = 25;
  double distance_cm = 60;     // camera to the centre of the face
  HeadRotation rotation;       // head rotation about the centre of the face
  RenderOptions options;       // lights, albedo, texture
};

struct HeadRender {
  cv::Mat image;         // BGR
  Landmarks2d landmarks; // exact projections of the 68 landmark vertices
  Camera camera;
};

// Triangles that a camera sees on a head: the skin (sub-geometries 0-4) and the
// eyeballs. Teeth and tongue hide behind closed lips; eyelashes and the transparent eye
// meshes would only add aliasing noise to the region images.
std::vector<uint8_t> visible_surface_mask(const FaceModel& model);

// The point the camera aims at: the mean of the 68 landmark vertices.
Eigen::Vector3d face_centre(const FaceModel& model, const std::vector<float>& vertices);

HeadRender render_head(const FaceModel& model, const std::vector<float>& vertices,
                       const HeadRenderSetup& setup, const std::vector<uint8_t>& triangle_mask);

}  // namespace headcast
