// read_image_or_throw: each way a user's image path can be wrong gets its own message.
#include "core/io/image_input.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"

namespace headcast {
namespace {

class ImageInput : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("headcast_image_input_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // The message of the Error read_image_or_throw(p) throws, or "" with a failure.
  static std::string error_of(const std::string& p) {
    try {
      read_image_or_throw(p);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "no file name: " << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error for " << p;
    return "";
  }

  std::filesystem::path dir_;
};

TEST_F(ImageInput, ReadsColourAndGrayAsBgr) {
  cv::Mat gray(20, 30, CV_8UC1, cv::Scalar(77));
  ASSERT_TRUE(cv::imwrite(path("gray.png"), gray));
  const cv::Mat img = read_image_or_throw(path("gray.png"));
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.size(), cv::Size(30, 20));
  EXPECT_EQ(img.at<cv::Vec3b>(3, 4), cv::Vec3b(77, 77, 77));
}

TEST_F(ImageInput, TellsTheCausesApart) {
  EXPECT_NE(error_of(path("missing.jpg")).find("not found"), std::string::npos);
  EXPECT_NE(error_of(dir_.string()).find("directory"), std::string::npos);
  std::ofstream(path("empty.jpg")).close();
  EXPECT_NE(error_of(path("empty.jpg")).find("empty"), std::string::npos);
  std::ofstream(path("notes.txt")) << "not an image\n";
  EXPECT_NE(error_of(path("notes.txt")).find("not a readable image"), std::string::npos);
  // A JPEG cut off inside its header.
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  std::vector<uchar> jpg;
  ASSERT_TRUE(cv::imencode(".jpg", img, jpg));
  std::ofstream(path("cut.jpg"), std::ios::binary).write(reinterpret_cast<const char*>(jpg.data()), 40);
  EXPECT_NE(error_of(path("cut.jpg")).find("not a readable image"), std::string::npos);
}

// (No test for a file without read permission: CI runs as root, who can read it anyway.)

}  // namespace
}  // namespace headcast
