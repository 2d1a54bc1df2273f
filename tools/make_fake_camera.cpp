// Writes a video as a Y4M file (YUV4MPEG2, 4:2:0) for Chromium's fake camera
// (--use-fake-device-for-media-stream --use-file-for-fake-video-capture=FILE), so the phone
// page's browser test films the bundled sample: make_fake_camera IN.avi OUT.y4m
// No FFmpeg needed: OpenCV reads the clip and converts each frame to I420.
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_fake_camera IN_VIDEO OUT.y4m\n");
    return 2;
  }
  cv::VideoCapture in(argv[1]);
  if (!in.isOpened()) {
    std::fprintf(stderr, "make_fake_camera: cannot open '%s'\n", argv[1]);
    return 1;
  }
  const int w = static_cast<int>(in.get(cv::CAP_PROP_FRAME_WIDTH));
  const int h = static_cast<int>(in.get(cv::CAP_PROP_FRAME_HEIGHT));
  const int fps = std::max(1, static_cast<int>(std::lround(in.get(cv::CAP_PROP_FPS))));
  std::ofstream out(argv[2], std::ios::binary);
  out << "YUV4MPEG2 W" << w << " H" << h << " F" << fps << ":1 Ip A1:1 C420\n";
  cv::Mat bgr, yuv;
  int frames = 0;
  while (in.read(bgr)) {
    if (bgr.cols != w || bgr.rows != h) break;
    cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);  // Y plane, then U, then V
    out << "FRAME\n";
    out.write(reinterpret_cast<const char*>(yuv.data), static_cast<std::streamsize>(yuv.total()));
    ++frames;
  }
  if (!out || frames == 0) {
    std::fprintf(stderr, "make_fake_camera: no frames written to '%s'\n", argv[2]);
    return 1;
  }
  std::fprintf(stderr, "make_fake_camera: %d frames %dx%d at %d fps -> %s\n", frames, w, h, fps,
               argv[2]);
  return 0;
}
