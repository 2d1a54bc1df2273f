// The eyelashes' strand texture and MASK material (core/io/eyelash_texture.h,
// attach_eyelash_strands): strands with alpha on transparent ground, not an opaque shell.
// References are the ICT model's eyelash UV layout as measured once (tile 6: six cards
// per eye, v bands 0.848-0.988, 0.682-0.822, 0.516-0.656 upper lids, 0.346-0.486,
// 0.180-0.320, 0.014-0.154 lower lids; left eye u 0.51-0.99, right eye 0.01-0.49; each
// card's root at its band's larger v).
#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"
#include "core/io/eyelash_texture.h"
#include "core/io/glb_writer.h"

namespace headcast {
namespace {

using json = nlohmann::json;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

const cv::Mat& texture() {
  static const cv::Mat t = make_eyelash_texture(model());
  return t;
}

// Fraction of texels with alpha 255 in the rectangle of tile UVs [u0, u1] x [v0, v1].
double opaque_fraction(const cv::Mat& bgra, double u0, double u1, double v0, double v1) {
  const int n = bgra.rows;
  const cv::Rect r(cvRound(u0 * n), cvRound((1 - v1) * n), cvRound((u1 - u0) * n),
                   cvRound((v1 - v0) * n));
  int opaque = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) opaque += bgra.at<cv::Vec4b>(y, x)[3] == 255;
  return static_cast<double>(opaque) / r.area();
}

TEST(EyelashTexture, IsStrandsOnTransparentGround) {
  const cv::Mat& t = texture();
  ASSERT_EQ(t.type(), CV_8UC4);
  ASSERT_EQ(t.size(), cv::Size(512, 512));
  // MASK draws alpha >= cutoff fully and the rest not at all: the file holds only those two.
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const uint8_t a = t.at<cv::Vec4b>(y, x)[3];
      ASSERT_TRUE(a == 0 || a == 255) << "texel " << x << "," << y << " alpha " << int(a);
    }
  // Between the cards (the gap between the two top bands), nothing.
  EXPECT_EQ(opaque_fraction(t, 0.0, 1.0, 0.826, 0.844), 0.0);
  // On a card: strands with gaps. A shell would be 1, no lashes 0.
  for (const auto& [u0, u1] : {std::pair{0.53, 0.97}, std::pair{0.03, 0.47}}) {
    const double card = opaque_fraction(t, u0, u1, 0.86, 0.98);
    EXPECT_GT(card, 0.15) << "u " << u0;
    EXPECT_LT(card, 0.6) << "u " << u0;
    // Denser at the root (the band's top, v near 0.988) than at the tip (v near 0.848),
    // where the shorter strands have ended and the others have thinned.
    const double root = opaque_fraction(t, u0, u1, 0.965, 0.985),
                 tip = opaque_fraction(t, u0, u1, 0.850, 0.870);
    EXPECT_GT(root, 0.3);
    EXPECT_GT(root, 2 * tip) << "root " << root << " tip " << tip;
  }
  // The colour is the recipe's everywhere, so filtering never pulls in a light fringe.
  const cv::Vec4b c = t.at<cv::Vec4b>(5, 5);
  EXPECT_EQ(cv::Vec3b(c[0], c[1], c[2]), EyelashRecipe{}.colour);
}

TEST(EyelashTexture, BadSizeIsAnError) {
  EyelashRecipe r;
  r.size = 8;
  EXPECT_THROW(make_eyelash_texture(model(), r), Error);
}

// The GLB's JSON chunk and BIN chunk.
std::pair<json, std::vector<uint8_t>> split_glb(const std::vector<uint8_t>& b) {
  uint32_t json_len, bin_len;
  std::memcpy(&json_len, &b[12], 4);
  std::memcpy(&bin_len, &b[20 + json_len], 4);
  return {json::parse(b.begin() + 20, b.begin() + 20 + json_len),
          std::vector<uint8_t>(b.begin() + 28 + json_len, b.begin() + 28 + json_len + bin_len)};
}

TEST(ExportEyelash, MaskMaterialWithAPngWhoseAlphaHidesTheGaps) {
  ExportMesh mesh = build_export_mesh(model(), model().neutral());
  const int index = attach_eyelash_strands(mesh, model());
  ASSERT_EQ(index, 0);
  const auto [gltf, bin] = split_glb(encode_glb(mesh));
  const json* lashes = nullptr;
  for (const auto& m : gltf["materials"])
    if (m["name"] == "eyelashes") lashes = &m;
  ASSERT_NE(lashes, nullptr);
  EXPECT_EQ((*lashes)["alphaMode"], "MASK");
  EXPECT_DOUBLE_EQ((*lashes)["alphaCutoff"].get<double>(), 0.5);
  EXPECT_EQ((*lashes)["doubleSided"], true);
  // White factor: the texture carries the colour (and the alpha, times factor alpha 1).
  EXPECT_EQ((*lashes)["pbrMetallicRoughness"]["baseColorFactor"], json({1.0, 1.0, 1.0, 1.0}));
  const int tex = (*lashes)["pbrMetallicRoughness"]["baseColorTexture"]["index"];
  const json& image = gltf["images"][gltf["textures"][tex]["source"].get<int>()];
  EXPECT_EQ(image["mimeType"], "image/png");
  const json& view = gltf["bufferViews"][image["bufferView"].get<int>()];
  const size_t at = view.value("byteOffset", size_t(0)), len = view["byteLength"];
  const cv::Mat png(1, static_cast<int>(len), CV_8U, const_cast<uint8_t*>(bin.data() + at));
  const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(decoded.type(), CV_8UC4);
  // The alpha the engines see, at the eyelash triangles' centroids: some on strands (drawn),
  // and most in the gaps (alpha 0 < cutoff: not drawn, the lid shows).
  int drawn = 0, hidden = 0;
  for (int t = 0; t < model().num_triangles(); ++t) {
    const int g = model().geometry_of_polygon(model().triangle_polygon()[t]);
    if (g != kEyelashesLeft && g != kEyelashesRight) continue;
    float u = 0, v = 0;
    for (int c = 0; c < 3; ++c) {
      const auto st = gltf_uv(model().uv()[2 * model().triangle_uv()[3 * t + c]],
                              model().uv()[2 * model().triangle_uv()[3 * t + c] + 1]);
      u += st[0] / 3, v += st[1] / 3;
    }
    const uint8_t a =
        decoded.at<cv::Vec4b>(std::min(511, int(v * 512)), std::min(511, int(u * 512)))[3];
    (a >= 128 ? drawn : hidden) += 1;
  }
  EXPECT_GT(drawn, 100);
  EXPECT_GT(hidden, drawn);
}

TEST(ExportEyelash, NoEyelashesNoTexture) {
  ExportOptions o;
  o.parts = {kFace, kHeadNeck};
  ExportMesh mesh = build_export_mesh(model(), model().neutral(), o);
  EXPECT_EQ(attach_eyelash_strands(mesh, model()), -1);
  EXPECT_TRUE(mesh.textures.empty());
}

}  // namespace
}  // namespace headcast
