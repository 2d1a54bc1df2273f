#include "capture/media_readers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "capture/capture_log.h"
#include "core/common/error.h"

namespace headcast::capture {

namespace fs = std::filesystem;

VideoFileReader::VideoFileReader(const std::string& path, double fps_override,
                                 const DecodeLimits& limits)
    : path_(path), limits_(limits) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("Video file '" + path + "' does not exist.");
  if (fs::is_directory(path, ec))
    throw Error("'" + path + "' is a directory; use images:" + path + " for a folder of stills.");
  if (!capture_.open(path, cv::CAP_FFMPEG))
    throw Error("Cannot decode video file '" + path + "' (FFmpeg could not open it).");
  const double fps = capture_.get(cv::CAP_PROP_FPS);
  // A missing or absurd rate in the container: assume a webcam's 30 fps.
  fps_ = fps_override > 0 ? fps_override : (std::isfinite(fps) && fps >= 1 && fps <= 1000 ? fps : 30.0);
  width_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
  height_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
  frames_ = static_cast<long>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
  std::string why;
  DecodeLimits declared = limits_;
  declared.expected_width = declared.expected_height = 0;
  if (check_frame_size(std::max(width_, 1), std::max(height_, 1), declared, &why) != Refusal::kNone)
    throw Error("Video file '" + path + "': " + why + ".");
}

bool VideoFileReader::retrieve(cv::Mat& bgr) {
  if (!capture_.retrieve(bgr) || bgr.empty()) return false;
  // A stream may change size mid-file; each frame is held to the limit.
  if (const Refusal r = check_frame_size(bgr.cols, bgr.rows, limits_, nullptr);
      r != Refusal::kNone) {
    process_decode_counts().count(r);
    bgr.release();
    return false;
  }
  return true;
}

bool VideoFileReader::rewind() {
  // Reopening is slower than seeking by a few ms but exact for every container and codec
  // (seeking to 0 lands on a key frame in theory, in practice not always).
  capture_.release();
  return capture_.open(path_, cv::CAP_FFMPEG);
}

std::string VideoFileReader::describe() const {
  return "file:" + path_ + " (" + std::to_string(width_) + "x" + std::to_string(height_) + " @" +
         std::to_string(static_cast<int>(std::lround(fps_))) + " fps, " + std::to_string(frames_) +
         " frames)";
}

namespace {

bool is_image_name(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".jpg", ".jpeg", ".png", ".bmp", ".tif",
                                                    ".tiff", ".webp", ".ppm", ".pgm", ".pnm"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return kExtensions.count(ext) != 0;
}

}  // namespace

ImageDirReader::ImageDirReader(const std::string& dir, double fps, const DecodeLimits& limits)
    : dir_(dir), fps_(fps), jpeg_(limits) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error("Image folder '" + dir + "' does not exist or is not a folder.");
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && is_image_name(it->path())) files_.push_back(it->path().string());
  if (ec) throw Error("Cannot list image folder '" + dir + "': " + ec.message() + ".");
  if (files_.empty()) throw Error("Image folder '" + dir + "' holds no images (.jpg, .png, ...).");
  std::sort(files_.begin(), files_.end());  // byte order: frame_0001 < frame_0002
}

bool ImageDirReader::grab() {
  if (next_ >= files_.size()) return false;
  ++next_;
  return true;
}

bool ImageDirReader::retrieve(cv::Mat& bgr) {
  if (next_ == 0) return false;
  std::ifstream in(files_[next_ - 1], std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
    cv::Mat decoded;  // a fresh matrix: the previous still may be in a consumer's hands
    if (!jpeg_.decode(bytes.data(), bytes.size(), decoded)) return false;
    bgr = decoded;
    return true;
  }
  try {
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);  // OpenCV's own pixel limit throws
  } catch (const cv::Exception& e) {
    process_decode_counts().count(Refusal::kTooLarge);
    capture_log(CaptureLogLevel::kWarn, "image '" + files_[next_ - 1] + "' refused: " + e.what());
    return false;
  }
  if (bgr.empty()) {
    process_decode_counts().count(Refusal::kCorrupt);
    return false;
  }
  if (const Refusal r = check_frame_size(bgr.cols, bgr.rows, jpeg_.limits(), nullptr);
      r != Refusal::kNone) {
    process_decode_counts().count(r);
    bgr.release();
    return false;
  }
  return true;
}

bool ImageDirReader::rewind() {
  next_ = 0;
  return true;
}

std::string ImageDirReader::describe() const {
  return "images:" + dir_ + " (" + std::to_string(files_.size()) + " images)";
}

}  // namespace headcast::capture
