#pragma once
// Tiny local camera servers for the network source tests: a TCP listener on 127.0.0.1
// (ephemeral port) with one thread, serving one client at a time. Frames carry their
// number as the 32-cell code (test_support.h), so tests can check order and freshness.
#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace headcast::capture::testing {

class TcpTestServer {
 public:
  TcpTestServer();
  virtual ~TcpTestServer();
  int port() const { return port_; }
  int connections() const { return connections_.load(); }
  int frames_sent() const { return frames_.load(); }
  // Closes the connection of the client being served after `frames` more frames (once).
  void drop_after(int frames) { drop_after_ = frames; }

 protected:
  void start();  // call at the end of the derived constructor
  void stop();   // call at the start of the derived destructor
  virtual void serve(int fd) = 0;
  bool stopping() const { return stop_.load(); }
  // Paces and counts a frame; returns false when the connection should be dropped.
  bool next_frame(uint32_t& number);
  static bool send_all(int fd, const void* data, size_t size);
  static bool send_all(int fd, const std::string& s) { return send_all(fd, s.data(), s.size()); }
  // Reads one request head (up to "\r\n\r\n"), skipping RTSP interleaved '$' packets.
  static bool read_request(int fd, std::string& pending, std::string& request, int timeout_ms);
  static std::vector<uint8_t> jpeg_frame(uint32_t number, bool subsample_420);

  int fps_ = 30;

 private:
  void run();
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0}, frames_{0}, drop_after_{-1};
  std::thread thread_;
};

// multipart/x-mixed-replace JPEG over HTTP, like phone "IP camera" apps.
class MjpegHttpServer : public TcpTestServer {
 public:
  MjpegHttpServer() { start(); }
  ~MjpegHttpServer() override { stop(); }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port()) + "/video"; }

 private:
  void serve(int fd) override;
};

// RTSP with RTP/JPEG (RFC 2435) interleaved over the TCP connection, the transport
// OpenCV's FFmpeg backend asks for by default.
class RtspJpegServer : public TcpTestServer {
 public:
  RtspJpegServer() { start(); }
  ~RtspJpegServer() override { stop(); }
  std::string url() const { return "rtsp://127.0.0.1:" + std::to_string(port()) + "/live"; }

 private:
  void serve(int fd) override;
  bool stream(int fd, std::string& pending);
};

}  // namespace headcast::capture::testing
