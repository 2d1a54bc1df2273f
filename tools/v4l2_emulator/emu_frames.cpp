#include "emu_frames.h"

#include <turbojpeg.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <linux/videodev2.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace headcast::v4l2emu {

namespace fs = std::filesystem;

FrameSynth::FrameSynth() : jpeg_(tjInitCompress()) {}
FrameSynth::~FrameSynth() {
  if (jpeg_) tjDestroy(static_cast<tjhandle>(jpeg_));
}

void FrameSynth::set_source(const std::string& source) {
  if (source == source_) return;
  source_ = source;
  video_.release();
  images_.clear();
  next_image_ = 0;
  if (source.empty() || source == "pattern") return;
  std::error_code ec;
  if (fs::is_directory(source, ec)) {
    for (const auto& e : fs::directory_iterator(source, ec))
      if (e.is_regular_file(ec)) images_.push_back(e.path().string());
    std::sort(images_.begin(), images_.end());
  } else {
    video_.open(source, cv::CAP_FFMPEG);
  }
  if (images_.empty() && !video_.isOpened())
    std::fprintf(stderr, "headcast v4l2 emulator: cannot read source '%s'; using the test pattern\n",
                 source.c_str());
}

void draw_test_pattern(cv::Mat& bgr, uint32_t sequence) {
  static const cv::Scalar kBars[8] = {{255, 255, 255}, {0, 255, 255}, {255, 255, 0}, {0, 255, 0},
                                      {255, 0, 255},   {0, 0, 255},   {255, 0, 0},   {0, 0, 0}};
  const int w = bgr.cols, h = bgr.rows, strip = h / 8;
  for (int i = 0; i < 8; ++i)
    bgr(cv::Rect(i * w / 8, strip, (i + 1) * w / 8 - i * w / 8, h - strip)).setTo(kBars[i]);
  for (int bit = 0; bit < 32; ++bit) {
    const bool on = (sequence >> (31 - bit)) & 1u;
    bgr(cv::Rect(bit * w / 32, 0, (bit + 1) * w / 32 - bit * w / 32, strip))
        .setTo(on ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0));
  }
}

cv::Mat FrameSynth::picture(int width, int height, uint32_t sequence) {
  cv::Mat src;
  if (video_.isOpened()) {
    if (!video_.read(src) || src.empty()) {  // end of the clip: loop
      video_.release();
      video_.open(source_, cv::CAP_FFMPEG);
      video_.read(src);
    }
  } else if (!images_.empty()) {
    for (size_t tries = 0; tries < images_.size() && src.empty(); ++tries)
      src = cv::imread(images_[next_image_++ % images_.size()], cv::IMREAD_COLOR);
  }
  cv::Mat out(height, width, CV_8UC3);
  if (src.empty()) {
    draw_test_pattern(out, sequence);
  } else {
    cv::resize(src, out, out.size(), 0, 0, cv::INTER_AREA);
  }
  return out;
}

void bgr_to_yuyv(const cv::Mat& bgr, uint8_t* out) {
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    uint8_t* o = out + static_cast<size_t>(y) * bgr.cols * 2;
    for (int x = 0; x + 1 < bgr.cols; x += 2, p += 6, o += 4) {
      const int b0 = p[0], g0 = p[1], r0 = p[2], b1 = p[3], g1 = p[4], r1 = p[5];
      const int b = (b0 + b1) / 2, g = (g0 + g1) / 2, r = (r0 + r1) / 2;
      o[0] = static_cast<uint8_t>(16 + ((66 * r0 + 129 * g0 + 25 * b0 + 128) >> 8));
      o[1] = static_cast<uint8_t>(128 + ((-38 * r - 74 * g + 112 * b + 128) >> 8));
      o[2] = static_cast<uint8_t>(16 + ((66 * r1 + 129 * g1 + 25 * b1 + 128) >> 8));
      o[3] = static_cast<uint8_t>(128 + ((112 * r - 94 * g - 18 * b + 128) >> 8));
    }
  }
}

std::vector<uint8_t> FrameSynth::encode_mjpeg(const cv::Mat& bgr) {
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  // 4:2:2 at quality 85: what typical UVC webcams send.
  if (!jpeg_ || tjCompress2(static_cast<tjhandle>(jpeg_), bgr.data, bgr.cols, static_cast<int>(bgr.step[0]),
                            bgr.rows, TJPF_BGR, &buf, &size, TJSAMP_422, 85, 0) != 0) {
    if (buf) tjFree(buf);
    return {};
  }
  std::vector<uint8_t> out(buf, buf + size);
  tjFree(buf);
  return out;
}

namespace {

// Makes the SOF segment's length field impossible: libjpeg rejects the header outright.
void break_jpeg_header(std::vector<uint8_t>& jpeg) {
  for (size_t i = 2; i + 3 < jpeg.size(); ++i) {
    if (jpeg[i] == 0xFF && (jpeg[i + 1] == 0xC0 || jpeg[i + 1] == 0xC1 || jpeg[i + 1] == 0xC2)) {
      jpeg[i + 2] = 0x00;
      jpeg[i + 3] = 0x02;
      return;
    }
  }
}

}  // namespace

std::vector<uint8_t> FrameSynth::produce(uint32_t fourcc, int width, int height, uint32_t sequence,
                                         int corrupt_every) {
  const cv::Mat bgr = picture(width, height, sequence);
  std::vector<uint8_t> bytes;
  if (fourcc == V4L2_PIX_FMT_YUYV) {
    bytes.resize(static_cast<size_t>(width) * height * 2);
    bgr_to_yuyv(bgr, bytes.data());
  } else {
    bytes = encode_mjpeg(bgr);
  }
  if (corrupt_every > 0 && (sequence + 1) % static_cast<uint32_t>(corrupt_every) == 0) {
    const bool truncate = ((sequence + 1) / static_cast<uint32_t>(corrupt_every)) % 2 == 1;
    if (fourcc == V4L2_PIX_FMT_YUYV) {
      bytes.resize(bytes.size() / 2);
    } else if (truncate) {
      bytes.resize(bytes.size() * 2 / 5);
    } else {
      break_jpeg_header(bytes);
    }
  }
  return bytes;
}

}  // namespace headcast::v4l2emu
