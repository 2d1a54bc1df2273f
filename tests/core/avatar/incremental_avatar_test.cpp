// core/avatar: the topology matches the GLB's export mesh, and the incremental avatar
// makes a version only when a slot changed something.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/avatar/avatar_glb.h"
#include "core/avatar/avatar_topology.h"
#include "core/avatar/incremental_avatar.h"
#include "core/database/head_database.h"
#include "core/io/glb_writer.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

TEST(AvatarTopology, ExpandsToTheExportMeshPositions) {
  const AvatarTopology t = AvatarTopology::build(model());
  const ExportMesh mesh = build_export_mesh(model(), model().neutral());
  ASSERT_EQ(t.num_export_vertices(), mesh.num_vertices());
  EXPECT_LT(t.num_positions(), mesh.num_vertices());  // seams are sent once
  const std::vector<float> expanded = t.expand(t.positions_m(model().neutral()));
  ASSERT_EQ(expanded.size(), mesh.positions.size());
  for (size_t i = 0; i < expanded.size(); ++i) ASSERT_NEAR(expanded[i], mesh.positions[i], 1e-6f);
  EXPECT_EQ(t.primitives.size(), mesh.primitives.size());
  EXPECT_EQ(t.landmark_positions.size(), 68u);
  EXPECT_EQ(t.morph_target_names.size(), 53u);
}

class IncrementalAvatarTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    db_ = new HeadDatabase(HeadDatabase::build(model(), sample_database_heads(model(), 12, 5)));
    regions_ = new ShapeReconstructor(model(), *db_);
    fitter_ = new LandmarkFitter(model());
    shape_ = new ShapeMethods(*regions_, *fitter_);
    const cv::Mat img = cv::imread(std::string(HEADCAST_TEST_DATA_DIR) + "/samples/frontal.jpg");
    view_ = new SelectedFrame;
    view_->image = img;
    view_->landmarks = make_dlib_landmark_detector()->detect(img).at(0);
    view_->intrinsics = PoseIntrinsics::for_image(img.size());
    view_->score = 1.0;
  }
  static void TearDownTestSuite() {
    delete shape_;
    delete fitter_;
    delete regions_;
    delete db_;
    delete view_;
  }
  static HeadDatabase* db_;
  static ShapeReconstructor* regions_;
  static LandmarkFitter* fitter_;
  static ShapeMethods* shape_;
  static SelectedFrame* view_;
};
HeadDatabase* IncrementalAvatarTest::db_ = nullptr;
ShapeReconstructor* IncrementalAvatarTest::regions_ = nullptr;
LandmarkFitter* IncrementalAvatarTest::fitter_ = nullptr;
ShapeMethods* IncrementalAvatarTest::shape_ = nullptr;
SelectedFrame* IncrementalAvatarTest::view_ = nullptr;

// With the paper's method (frontal only) side views never change the shape.
TEST_F(IncrementalAvatarTest, VersionsFollowSlotRevisions) {
  IncrementalAvatar avatar(*shape_, {}, ShapeMethod::kRegions);
  AvatarSlots slots;
  EXPECT_FALSE(avatar.update(slots)) << "no frontal, no shape";
  slots.best[1] = *view_;  // a side view alone
  slots.revision[1] = 1;
  EXPECT_FALSE(avatar.update(slots));
  slots.best[0] = *view_;
  slots.revision[0] = 1;
  auto v1 = avatar.update(slots);
  ASSERT_TRUE(v1);
  EXPECT_EQ(v1->mesh_version, 1u);
  EXPECT_EQ(v1->texture_version, 0u);
  EXPECT_FALSE(avatar.update(slots)) << "nothing changed";
  slots.revision[2] = 1;
  slots.best[2] = *view_;
  EXPECT_FALSE(avatar.update(slots)) << "without a texture function a side view changes nothing";
  slots.revision[0] = 2;
  auto v2 = avatar.update(slots);
  ASSERT_TRUE(v2);
  EXPECT_EQ(v2->mesh_version, 2u);
  // Every version is a complete avatar.
  EXPECT_GT(encode_avatar_glb(model(), *v2).size(), 100000u);
}

TEST_F(IncrementalAvatarTest, SideViewsRetextureWhenATextureFunctionIsGiven) {
  int calls = 0;
  IncrementalAvatar avatar(
      *shape_,
      [&](const std::vector<float>&, const AvatarSlots&) {
        ++calls;
        cv::Mat img(64, 64, CV_8UC3, cv::Scalar(90, 120, 200));
        std::vector<uint8_t> jpg;
        cv::imencode(".jpg", img, jpg);
        return std::optional<AvatarTextures>(AvatarTextures{{"skin", ExportTexture{"image/jpeg", jpg}}});
      },
      ShapeMethod::kRegions);
  AvatarSlots slots;
  slots.best[0] = *view_;
  slots.revision[0] = 1;
  auto v1 = avatar.update(slots);
  ASSERT_TRUE(v1);
  EXPECT_EQ(v1->texture_version, 0u) << "the shape comes first, untextured";
  auto v1t = avatar.update(slots);
  ASSERT_TRUE(v1t);
  EXPECT_EQ(v1t->mesh_version, 1u);
  EXPECT_EQ(v1t->texture_version, 1u);
  EXPECT_FALSE(avatar.update(slots));
  slots.best[1] = *view_;
  slots.revision[1] = 1;
  auto v2 = avatar.update(slots);
  ASSERT_TRUE(v2);
  EXPECT_EQ(v2->mesh_version, 1u) << "a side view keeps the shape";
  EXPECT_EQ(v2->texture_version, 2u);
  EXPECT_EQ(calls, 2);
  EXPECT_GT(encode_avatar_glb(model(), *v2).size(), 100000u);
}

// The default method (robust-fit) uses the side views' landmarks: a new side view makes a
// new shape first, then its texture.
TEST_F(IncrementalAvatarTest, WithTheDefaultMethodSideViewsRefineTheShape) {
  int calls = 0;
  IncrementalAvatar avatar(*shape_, [&](const std::vector<float>&, const AvatarSlots&) {
    ++calls;
    return std::optional<AvatarTextures>(AvatarTextures{});
  });
  AvatarSlots slots;
  slots.best[0] = *view_;
  slots.revision[0] = 1;
  const auto v1 = avatar.update(slots);
  ASSERT_TRUE(v1);
  ASSERT_TRUE(avatar.update(slots));  // its texture
  EXPECT_FALSE(avatar.update(slots));
  slots.best[2] = *view_;
  slots.revision[2] = 1;
  const auto v2 = avatar.update(slots);
  ASSERT_TRUE(v2);
  EXPECT_EQ(v2->mesh_version, 2u) << "a side view refines the shape";
  EXPECT_NE(*v2->vertices_cm, *v1->vertices_cm);
  const auto v2t = avatar.update(slots);
  ASSERT_TRUE(v2t);
  EXPECT_EQ(v2t->mesh_version, 2u);
  EXPECT_EQ(v2t->texture_mesh_version, 2u);
  EXPECT_FALSE(avatar.update(slots));
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace headcast
