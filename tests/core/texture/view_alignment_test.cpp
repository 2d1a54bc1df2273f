// Photometric alignment of the views' cameras (core/texture/view_alignment.h): renders of
// a head with a detailed texture at yaw 0 and +-30, whose side cameras are moved off by a
// known rotation and translation; the alignment against the frontal view must bring them
// back onto the cameras that made the renders.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/texture/image_band.h"
#include "core/texture/view_alignment.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

struct Scene {
  test::SyntheticHead head = test::synthetic_head(1024);
  // The cameras PnP finds on the exact landmarks of the true mesh: the renders' own.
  std::vector<TextureView> views =
      test::render_views(head, {{0, 0, 0}, {30, 0, 0}, {-30, 0, 0}}, head.truth);
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// Mean image distance (px) between where two cameras put the face's vertices.
double displacement_px(const Camera& a, const Camera& b) {
  const FaceModel& m = test::ict_model();
  const GeometryRange& face = m.geometries()[kFace];
  const std::vector<float>& x = scene().head.truth;
  double sum = 0;
  int n = 0;
  for (int v = face.v_first; v <= face.v_last; v += 8, ++n)
    sum += (a.project({x[3 * v], x[3 * v + 1], x[3 * v + 2]}) -
            b.project({x[3 * v], x[3 * v + 1], x[3 * v + 2]}))
               .norm();
  return sum / n;
}

// The camera's view of the head turned by `yaw_deg` and tilted by `pitch_deg` about the
// head's centre and moved by `shift_cm`: the kind of error PnP on detected landmarks makes.
Camera moved(const Camera& c, double yaw_deg, double pitch_deg, const Eigen::Vector3d& shift_cm) {
  Camera out = c;
  const Eigen::Matrix3d dR = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
  const Eigen::Vector3d centre = c.t;  // the model's origin, in the camera's frame
  out.R = dR * c.R;
  out.t = dR * (c.t - centre) + centre + shift_cm;
  return out;
}

TEST(ViewAlignment, BringsMovedSideCamerasBackOntoTheirViews) {
  std::vector<TextureView> views = scene().views;
  views[1].camera = moved(views[1].camera, 2.0, -1.5, {0.15, -0.1, 0});
  views[2].camera = moved(views[2].camera, -1.5, 2.0, {-0.1, 0.15, 0});
  const double off1 = displacement_px(views[1].camera, scene().views[1].camera);
  const double off2 = displacement_px(views[2].camera, scene().views[2].camera);
  ASSERT_GT(off1, 3.0);  // the planted error is several pixels
  ASSERT_GT(off2, 3.0);
  const ViewAlignment a = align_view_cameras(test::ict_model(), scene().head.truth, views, 0);
  EXPECT_EQ(a.shift_px[0], 0.0);  // the reference stays
  EXPECT_EQ(views[0].camera.R, scene().views[0].camera.R);
  for (int k = 1; k < 3; ++k) {
    EXPECT_GT(a.points[k], 1000) << "view " << k;
    EXPECT_GT(a.shift_px[k], 0.0) << "view " << k;
  }
  const double after1 = displacement_px(views[1].camera, scene().views[1].camera);
  const double after2 = displacement_px(views[2].camera, scene().views[2].camera);
  std::printf("off the truth: view 1 %.2f -> %.2f px, view 2 %.2f -> %.2f px\n", off1, after1, off2,
              after2);
  EXPECT_LT(after1, 1.0) << "from " << off1 << " px";
  EXPECT_LT(after2, 1.0) << "from " << off2 << " px";
}

TEST(ViewAlignment, LeavesAlignedCamerasWhereTheyAre) {
  std::vector<TextureView> views = scene().views;
  align_view_cameras(test::ict_model(), scene().head.truth, views, 0);
  for (int k = 1; k < 3; ++k)
    EXPECT_LT(displacement_px(views[k].camera, scene().views[k].camera), 1.0) << "view " << k;
}

// The cache the alignment fills for photo-fit must give what is made without it, and must
// not hand a side view the support of the camera it had before the alignment moved it.
TEST(ViewSamplingCache, ReusesOnlyWhatWasMadeForTheSameViewCameraAndHead) {
  const FaceModel& m = test::ict_model();
  std::vector<TextureView> views = scene().views;
  views[1].camera = moved(views[1].camera, 2.0, -1.5, {0.15, -0.1, 0});
  ViewSamplingCache cache;
  std::vector<TextureView> cached = views;
  align_view_cameras(m, scene().head.truth, cached, 0, {}, &cache);
  align_view_cameras(m, scene().head.truth, views, 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(cached[k].camera.R, views[k].camera.R) << "view " << k;
    EXPECT_EQ(cached[k].camera.t, views[k].camera.t) << "view " << k;
  }

  const std::vector<int32_t> tris = visible_triangles(m);
  const MeshView mesh{scene().head.truth.data(),         m.num_vertices(), tris.data(),
                      static_cast<int>(tris.size() / 3), nullptr,          nullptr};
  auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a != b, cv::NORM_INF) == 0;
  };
  for (int k = 0; k < 3; ++k) {
    // The side views' cameras moved: their supports are new, and each is the one of its
    // camera now.
    const ViewSupport& s = cache.support(cached[k], mesh);
    const ViewSupport fresh = ViewSupport::of(cached[k], mesh);
    EXPECT_TRUE(same(s.region, fresh.region)) << "view " << k;
    EXPECT_TRUE(same(s.depth, fresh.depth)) << "view " << k;
    const ImageBand& b = cache.band(cached[k], 1.0, 6.0);
    const ImageBand made = band_pass(cached[k], 1.0, 6.0);
    EXPECT_TRUE(same(b.value, made.value)) << "view " << k;
    EXPECT_TRUE(same(b.dx, made.dx)) << "view " << k;
    EXPECT_TRUE(same(b.dy, made.dy)) << "view " << k;
    EXPECT_EQ(b.origin, made.origin) << "view " << k;
    // The same image with other landmarks: another band (its window follows them).
    TextureView shifted = cached[k];
    for (cv::Point2f& q : shifted.landmarks) q += cv::Point2f(5, 3);
    const ImageBand& b_shifted = cache.band(shifted, 1.0, 6.0);
    EXPECT_NE(&b, &b_shifted) << "view " << k;
    EXPECT_EQ(b_shifted.origin, band_pass(shifted, 1.0, 6.0).origin) << "view " << k;
    EXPECT_EQ(&b, &cache.band(cached[k], 1.0, 6.0)) << "view " << k << ": made twice";
    EXPECT_NE(&b, &cache.band(cached[k], 2.0, 6.0)) << "view " << k << ": another band's sigma";
  }
  EXPECT_EQ(&cache.support(cached[0], mesh), &cache.support(cached[0], mesh));
  // Another head: a support of its own.
  std::vector<float> other = scene().head.truth;
  for (float& x : other) x *= 1.01f;
  const MeshView other_mesh{other.data(), m.num_vertices(),
                            tris.data(),  static_cast<int>(tris.size() / 3),
                            nullptr,      nullptr};
  const ViewSupport& o = cache.support(cached[0], other_mesh);
  EXPECT_NE(&o, &cache.support(cached[0], mesh));
  EXPECT_TRUE(same(o.depth, ViewSupport::of(cached[0], other_mesh).depth));
}

TEST(ViewAlignment, BadInputIsAnError) {
  std::vector<TextureView> views = scene().views;
  EXPECT_THROW(align_view_cameras(test::ict_model(), {1.f, 2.f, 3.f}, views, 0), Error);
  EXPECT_THROW(align_view_cameras(test::ict_model(), scene().head.truth, views, 3), Error);
  views[1].camera.width = 320;
  EXPECT_THROW(align_view_cameras(test::ict_model(), scene().head.truth, views, 0), Error);
}

}  // namespace
}  // namespace headcast
