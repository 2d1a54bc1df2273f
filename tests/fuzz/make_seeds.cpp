// Writes the seed corpora of tests/fuzz/corpus/ (run once; the seeds are committed):
//   make_seeds tests/fuzz/corpus
// Small valid inputs and the hostile ones of issue 13, so each fuzzer starts at the
// interesting edges instead of random bytes.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "headcast/v1/headcast.pb.h"
#include "tests/capture/jpeg_craft.h"

namespace {

void put(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string jpeg(const cv::Mat& m, std::vector<int> params) {
  std::vector<uint8_t> b;
  cv::imencode(".jpg", m, b, params);
  return {b.begin(), b.end()};
}

// A glTF 2.0 binary: header, JSON chunk (space-padded), BIN chunk.
std::string glb(const std::string& json, const std::string& bin) {
  std::string j = json;
  while (j.size() % 4) j += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = 12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size());
  std::string out = u32(0x46546C67) + u32(2) + u32(total) + u32(j.size()) + u32(0x4E4F534A) + j;
  if (!b.empty()) out += u32(b.size()) + u32(0x004E4942) + b;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  cv::Mat gradient(24, 32, CV_8UC3);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 32; ++x) gradient.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 8, y * 10, 128);
  const std::string small = jpeg(gradient, {cv::IMWRITE_JPEG_QUALITY, 80});
  const std::string progressive =
      jpeg(gradient, {cv::IMWRITE_JPEG_QUALITY, 60, cv::IMWRITE_JPEG_PROGRESSIVE, 1});
  cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(90));
  const std::string grey_jpeg = jpeg(grey, {cv::IMWRITE_JPEG_QUALITY, 70});
  const std::string huge = headcast::capture::testing::jpeg_declaring(40000, 40000);
  const std::string large = headcast::capture::testing::jpeg_declaring(30000, 30000);

  const std::string d = dir + "/fuzz_frame_decode/";
  put(d + "gradient_32x24.jpg", small);
  put(d + "progressive_32x24.jpg", progressive);
  put(d + "grey_16x16.jpg", grey_jpeg);
  put(d + "declares_40000x40000.jpg", huge);
  put(d + "declares_30000x30000.jpg", large);
  put(d + "truncated.jpg", small.substr(0, small.size() / 2));

  const std::string p = dir + "/fuzz_push_frames/";
  auto frame = [](const std::string& j, uint64_t seq, int64_t ts) {
    headcast::v1::PushedFrame f;
    f.set_jpeg(j);
    f.set_sequence(seq);
    f.set_timestamp_us(ts);
    return f.SerializeAsString();
  };
  put(p + "small.bin", frame(small, 1, 0));
  put(p + "declares_40000x40000.bin", frame(huge, 2, 123456));
  put(p + "truncated.bin", frame(small.substr(0, small.size() / 2), 3, 0));
  put(p + "not_jpeg.bin", frame("this is not a JPEG at all", 4, -1));

  const std::string c = dir + "/fuzz_config/";
  put(c + "full.json",
      R"({"source": "v4l2:/dev/video0", "listen": "127.0.0.1:50051", "out_dir": "/tmp/x",)"
      R"( "gone_timeout_s": 3, "method": "robust-fit", "max_frame_pixels": 16777216,)"
      R"( "out_max_files": 10, "out_max_bytes": 1000000, "reflection": false, "metrics": "127.0.0.1:9464"})");
  put(c + "wrong_type.json", R"({"gone_timeout_s": "three"})");
  put(c + "unknown_key.json", R"({"fsp": 30})");
  put(c + "not_object.json", R"([1, 2, 3])");

  const std::string u = dir + "/fuzz_source_uri/";
  put(u + "v4l2.txt", "v4l2:/dev/video0?width=1280&height=720&fps=30&format=mjpeg");
  put(u + "file.txt", "file:clip.mp4?realtime=1&loop=1");
  put(u + "file_url.txt", "file:///abs/clip.mp4?fps=25");
  put(u + "images.txt", "images:DIR?fps=10&loop=1");
  put(u + "http.txt", "http://user:pw@phone:8080/video?x=1");
  put(u + "bare.txt", "clip.mp4");

  const std::string g = dir + "/fuzz_glb_reader/";
  const std::string tri_bin = std::string(
      "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
      "\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00"
      "\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00",
      36);
  put(g + "triangle.glb",
      glb(R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36}],)"
          R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
          R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
          R"("min":[0,0,0],"max":[1,1,0]}],)"
          R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}],"extras":{"targetNames":["a"]}}],)"
          R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})",
          tri_bin));
  put(g + "json_only.glb", glb(R"({"asset":{"version":"2.0"}})", ""));
  return 0;
}
