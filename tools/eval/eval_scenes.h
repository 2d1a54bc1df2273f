#pragma once
// Held-out test heads for the evaluation (docs/EVALUATION.md), with known shape, pose and
// camera, rendered like a webcam frame:
//   in-model:     ICT identities that are not in the database (another seed than its
//                 20190217), with small random expressions;
//   out-of-model: Surrey Face Model samples (tools/eval/surrey_model.h, non-commercial:
//                 evaluation only), which no ICT shape reproduces exactly.
// Both are textured from a real photo (tools/eval/photo_faces.h) and drawn by the
// project's renderer in the ICT model frame (cm; +x the subject's left, +y up, +z out of
// the face), so core/render/camera.h's HeadRotation conventions hold for both.
//
// The truth is in millimetres in that frame:
//   truth surface  ICT: the narrow face area (vertices 0..6705, no ears, neck or upper
//                  forehead) of the Face geometry; SFM: the whole SFM mesh (a face mask
//                  to the ears).
//   scan points    the truth surface's vertices within kScanRadiusMm of the nose tip
//                  (iBUG 31), standing in for NoW's cropped face scan.
//   NoW landmarks  iBUG 37, 40, 43, 46, 31, 49, 55 (eye corners, nose tip, mouth corners:
//                  kNowLandmarkIbug of tools/eval/now_error.h, in that order).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"
#include "core/render/rasterizer.h"
#include "core/regions/face_regions.h"
#include "core/tracking/tracking_types.h"

namespace headcast {
class FaceModel;
class LandmarkDetector;
}  // namespace headcast

namespace headcast::eval {

class SurreyModel;

constexpr double kScanRadiusMm = 95;

struct EvalLighting {
  std::vector<DirectionalLight> lights = paper_five_lights();
  float ambient = 0.12f;
};
// paper_five_lights() with every light's intensity scaled by U(0.6, 1.4) and its direction
// tilted by up to 20 degrees, and the ambient U(0.08, 0.18): deterministic in the seed.
EvalLighting varied_lighting(uint64_t seed);

// One rendered frame with its truth. ICT heads have all 68 landmarks defined (fixed
// vertices), but on a turned head the jaw points 1-17 are not where a 2D detector puts the
// visible outline; the SFM leaves the outline undefined.
struct EvalFrame {
  cv::Mat image;                   // 640x480 BGR
  Landmarks2d landmarks;           // exact projections (corner-origin pixels); NaN where undefined
  std::array<bool, 68> defined{};  // SFM: false for 1-8, 10-17, 61, 65
  PoseIntrinsics intrinsics;       // fx = fy = image width, principal point at the centre
  HeadRotation rotation;           // the true head rotation
  Camera camera;                   // the true camera: X_cam = R * X_model(cm) + t
};

struct EvalSurface {
  std::vector<float> vertices_mm;  // V*3
  std::vector<int32_t> triangles;  // T*3, CCW seen from outside
};

// What EvalSubject::render draws (model frame, cm; one texture atlas).
struct EvalRenderMesh {
  std::vector<float> vertices_cm;
  std::vector<int32_t> triangles, triangle_uv;
  std::vector<float> uv;                  // OBJ convention; tile 0 is `texture`
  std::vector<uint8_t> triangle_mask;     // empty: draw all
  cv::Mat texture;                        // BGR
  cv::Vec3f albedo;                       // BGR 0..1 for untextured triangles (skin tone)
  std::array<int, 68> landmark_vertex{};  // -1: undefined
  Eigen::Vector3d face_centre_cm = Eigen::Vector3d::Zero();  // the camera aims here
  cv::Vec3b background{120, 110, 90};
};

struct EvalSubject {
  static constexpr int kWidth = 640, kHeight = 480;
  static constexpr double kDistanceCm = 48;  // camera to face centre: the face ~200 px tall

  std::string name;
  bool out_of_model = false;
  uint64_t seed = 0;  // the subject's own seed (views, lighting)
  std::string photo;  // the texture's source photo (PhotoFace::name)
  EvalSurface truth;
  std::vector<float> scan_points_mm;  // N*3
  std::array<Eigen::Vector3d, 7> now_landmarks_mm;
  EvalRenderMesh mesh;
  // The head the novel views' truth is drawn from, when it is not the one the stills show
  // (method_eval --smile: smiling stills, a neutral avatar judged against the neutral
  // head); empty: mesh.vertices_cm.
  std::vector<float> novel_vertices_cm;

  // The head rotated by `rotation` about its face centre, kDistanceCm in front of a camera
  // with fx = image width; lit by `lighting`. focal_scale != 1: fx = focal_scale * width and
  // the head focal_scale * kDistanceCm away (the same size in the image, a longer lens).
  EvalFrame render(const HeadRotation& rotation, const EvalLighting& lighting = {},
                   double focal_scale = 1) const;
};

// n ICT heads sample_database_heads(model, n, seed)[k] (seed 777 by default; the database
// is 20190217), each with 3 random expressions at weights U(0, 0.3), textured by
// build_texture from photo k % num_photo_faces(). `model` is not referenced afterwards.
std::vector<EvalSubject> in_model_subjects(const FaceModel& model, LandmarkDetector& detector,
                                           int n, uint64_t seed = 777);
// n SFM heads with coefficients sample_surrey_coefficients(s_k) (s_k from EvalRandom(seed)),
// textured by bake_surrey_texture from photo (k + 4) % num_photo_faces() (other photos than
// the first in-model heads').
std::vector<EvalSubject> out_of_model_subjects(const SurreyModel& sfm, LandmarkDetector& detector,
                                               int n, uint64_t seed = 2016);

struct EvalStill {
  Slot slot = Slot::kFrontal;
  EvalLighting lighting;
  EvalFrame frame;
};
// The smile of the expression tests (mouthSmile_L/R 0.7, jawOpen 0.5; issue 10's "smiling
// with the mouth open") added to a head of the model's topology: method_eval --smile and
// tests/tools/eval/textured_expression_leak_test.cpp.
void add_open_smile(const FaceModel& model, std::vector<float>& vertices_cm);

// Frontal (yaw 0), left (yaw -30: the camera sees the subject's left cheek, Slot::kLeft)
// and right (yaw +30), each with pitch and roll jitter U(-3, 3) degrees and its own
// varied_lighting(): deterministic in subject.seed.
std::vector<EvalStill> standard_views(const EvalSubject& subject);

// Writes <dir>/<name>_<slot>.png for every still and <dir>/<name>.json with the subject
// (name, out_of_model, photo) and per still the rotation, intrinsics, camera R and t (cm)
// and the 68 landmarks (null where undefined). Creates dir; throws Error if it cannot write.
void write_stills(const std::string& dir, const EvalSubject& subject,
                  const std::vector<EvalStill>& stills);

}  // namespace headcast::eval
