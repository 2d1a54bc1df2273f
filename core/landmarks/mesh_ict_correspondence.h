#pragma once
// Where MediaPipe's 468 face-mesh points lie on the ICT face model: a fixed table of one ICT
// triangle and barycentric weights per point, made once and committed:
//   data/mediapipe/ict_correspondence_geometric.txt (tools/mediapipe/make_ict_correspondence.cpp):
//     the canonical face aligned to the ICT neutral on the 51 shared iBUG points 18-68,
//     then each point snapped to the ICT skin;
//   data/mediapipe/ict_correspondence.txt, the default (tools/mediapipe/
//     calibrate_ict_correspondence.cpp): each point of the geometric table moved to where
//     the network puts it on rendered ICT heads. On the head-turn video (a head not among
//     the training heads) the dense pose's pitch bias goes from -2.9 to -0.4 degrees. The same weights place the points on any
// ICT shape (identity and expression), so a pose or a fit can use the subject's current
// shape rather than the neutral.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace headcast {

class MeshIctCorrespondence {
 public:
  struct Entry {
    std::array<int, 3> vertices;
    std::array<double, 3> weights;
  };

  // path empty: data_path("mediapipe/ict_correspondence.txt"). Throws Error naming the file
  // if it is missing, malformed, or has other than 468 entries.
  static MeshIctCorrespondence load(const std::string& path = "");

  // The 468 points on `shape` (V*3 floats, cm, the ICT topology). Throws Error if the
  // shape has fewer vertices than the table refers to.
  std::vector<Eigen::Vector3d> points(const std::vector<float>& shape) const;

  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
  int max_vertex_ = -1;
};

}  // namespace headcast
