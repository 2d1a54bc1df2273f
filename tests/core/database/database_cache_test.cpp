#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/database/head_importer.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;

struct DatabaseCache : ::testing::Test {
  static void SetUpTestSuite() {
    model = new FaceModel(FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict"));
    db = new HeadDatabase(HeadDatabase::build(*model, sample_database_heads(*model, 12, 99)));
  }
  static void TearDownTestSuite() {
    delete db;
    delete model;
  }
  void SetUp() override {
    dir = fs::temp_directory_path() / ("headcast-db-test-" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  static std::string expect_error(const std::string& path) {
    try {
      HeadDatabase::load(path, *model);
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "loading " << path << " did not fail";
    return "";
  }
  static FaceModel* model;
  static HeadDatabase* db;
  fs::path dir;
};
FaceModel* DatabaseCache::model = nullptr;
HeadDatabase* DatabaseCache::db = nullptr;

TEST_F(DatabaseCache, SaveAndLoadGiveTheSameDatabase) {
  const std::string path = (dir / "db.hcdb").string();
  db->save(path);
  const HeadDatabase back = HeadDatabase::load(path, *model);
  ASSERT_EQ(back.num_heads(), 12);
  EXPECT_EQ(back.name(3), db->name(3));
  EXPECT_EQ(std::vector<float>(back.head_vertices(5), back.head_vertices(5) + 300),
            std::vector<float>(db->head_vertices(5), db->head_vertices(5) + 300));
  // The loaded models give the same errors for the same query.
  for (int r = 0; r < kNumRegions; ++r) {
    const cv::Mat& q = db->region(static_cast<Region>(r)).images[2];
    EXPECT_EQ(back.region_errors(static_cast<Region>(r), q), db->region_errors(static_cast<Region>(r), q));
  }
}

TEST_F(DatabaseCache, SampledHeadsAreReproducible) {
  const auto a = sample_database_heads(*model, 3, 5), b = sample_database_heads(*model, 3, 5);
  EXPECT_EQ(a[2].vertices, b[2].vertices);
  EXPECT_NE(a[1].vertices, a[2].vertices);
}

TEST_F(DatabaseCache, MissingTruncatedCorruptAndForeignFilesAreClearErrors) {
  const std::string path = (dir / "db.hcdb").string();
  EXPECT_NE(expect_error(path).find("cannot open"), std::string::npos);
  db->save(path);
  std::vector<char> bytes(fs::file_size(path));
  std::ifstream(path, std::ios::binary).read(bytes.data(), bytes.size());
  {  // truncated
    std::ofstream(path, std::ios::binary).write(bytes.data(), bytes.size() / 2);
    EXPECT_NE(expect_error(path).find("corrupt"), std::string::npos);
  }
  {  // one flipped byte in the payload
    std::vector<char> bad = bytes;
    bad[bad.size() / 3] ^= 0x40;
    std::ofstream(path, std::ios::binary).write(bad.data(), bad.size());
    EXPECT_NE(expect_error(path).find("corrupt"), std::string::npos);
  }
  {  // not a database at all
    std::ofstream(path) << "hello";
    EXPECT_NE(expect_error(path).find("not a headcast database"), std::string::npos);
  }
}

TEST_F(DatabaseCache, ImportsAFolderOfObjHeadsAndRejectsWrongTopology) {
  for (int i = 0; i < 3; ++i) {
    std::ofstream obj(dir / ("head" + std::to_string(i) + ".obj"));
    const float* v = db->head_vertices(i);
    for (int k = 0; k < model->num_vertices(); ++k) obj << "v " << v[3 * k] << ' ' << v[3 * k + 1] << ' ' << v[3 * k + 2] << '\n';
  }
  const auto heads = import_heads(*model, dir.string());
  ASSERT_EQ(heads.size(), 3u);
  EXPECT_EQ(heads[1].name, "head1");
  EXPECT_NEAR(heads[1].vertices[100], db->head_vertices(1)[100], 1e-4);
  std::ofstream(dir / "head9.obj") << "v 1 2 3\n";
  try {
    import_heads(*model, dir.string());
    FAIL() << "a 1-vertex OBJ was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("head9.obj' has 1 vertices"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace headcast
