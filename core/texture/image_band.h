#pragma once
// What photometric fits sample from a view (view_alignment.h and the photometric identity
// fit): the grey image band-passed (a difference of Gaussians: the lights differ from view
// to view, and skin's shading is smooth where its detail is not) with its gradient, and
// where on the view a head's surface point may be sampled at all.
#include <Eigen/Core>
#include <deque>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/render/rasterizer.h"
#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

// The band over the face's part of the view only (its landmarks' box with a margin for the
// blur), which is what makes it cheap. origin: the view's pixel of value(0, 0).
struct ImageBand {
  cv::Mat value, dx, dy;  // CV_32F
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();

  // Bilinear at a view pixel position (camera.h's convention: the origin is the top-left
  // pixel's corner); false outside the band.
  bool sample(const Eigen::Vector2d& p, float& v) const;
  bool sample(const Eigen::Vector2d& p, float& v, float& gx, float& gy) const;
};

// detail_sigma_px: the Gaussian of the detail kept; shading_sigma_px: of the shading removed.
ImageBand band_pass(const TextureView& view, double detail_sigma_px, double shading_sigma_px);

// Where a view may be sampled: inside its landmark hull and the rendered head, clear of
// the head's silhouette, and the head's z-buffer for visibility.
struct ViewSupport {
  cv::Mat region;  // CV_8U
  cv::Mat depth;   // CV_32F camera z (cm), +inf off the head

  static ViewSupport of(const TextureView& view, const MeshView& mesh);
  // In the region, not hidden, and facing the camera by at least min_cos (n: the unit
  // normal at x, model frame).
  bool sees(const TextureView& view, const Eigen::Vector3d& x, const Eigen::Vector3d& n,
            float min_cos) const;
};

// The bands and supports that photometric fits run one after the other on the same views
// share: the alignment and photo-fit band-pass every view at the same sigmas and draw the
// reference view's z-buffer for the same head and camera (three band-passes and a z-buffer). An
// entry is reused only for the same image, landmarks and sigmas (a band) or the same image,
// camera and head (a support), so a camera the alignment moved gets a support of its own.
// An image is known by its pixels' address, size and stride: the cache is for the views of
// one reconstruction, whose images stay alive and unchanged while it is used. A head is
// known by a 64-bit hash of its vertices and triangles. What it returns shares the cache's
// pixels (cv::Mat): read it, or copy it before writing.
class ViewSamplingCache {
 public:
  const ImageBand& band(const TextureView& view, double detail_sigma_px, double shading_sigma_px);
  const ViewSupport& support(const TextureView& view, const MeshView& mesh);

 private:
  struct ImageKey {
    const uchar* data;
    int rows, cols;
    size_t step;
    bool operator==(const ImageKey& o) const {
      return data == o.data && rows == o.rows && cols == o.cols && step == o.step;
    }
    static ImageKey of(const cv::Mat& m) { return {m.data, m.rows, m.cols, m.step[0]}; }
  };
  struct BandEntry {
    ImageKey image;
    Landmarks2d landmarks;
    double detail, shading;
    ImageBand band;
  };
  struct SupportEntry {
    ImageKey image;
    Landmarks2d landmarks;
    Camera camera;
    uint64_t mesh_hash;  // of the head's vertices and triangles (a copy of them cost page faults)
    ViewSupport support;
  };
  // Few entries: a linear search. Deques, so that a returned reference stays valid.
  std::deque<BandEntry> bands_;
  std::deque<SupportEntry> supports_;
};

// The triangles of the surface a camera sees on the head (visible_surface_mask), as the
// depth buffers want them.
std::vector<int32_t> visible_triangles(const FaceModel& model);

// Throws Error, its message starting with `what`, unless `vertices` is a mesh of the model,
// `reference` one of the views, and every view an 8-bit BGR image with a camera of its size.
void check_views_with_cameras(const FaceModel& model, const std::vector<float>& vertices,
                              const std::vector<TextureView>& views, size_t reference,
                              const std::string& what);

// 1.4826 * median |v|: the standard deviation of Gaussian noise, robust to outliers.
double robust_sd(std::vector<double> v);

}  // namespace headcast
