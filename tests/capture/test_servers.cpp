#include "test_servers.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <turbojpeg.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "test_support.h"

namespace headcast::capture::testing {

TcpTestServer::TcpTestServer() {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;  // ephemeral: parallel tests never collide
  socklen_t len = sizeof addr;
  if (listen_fd_ < 0 || ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listen_fd_, 4) != 0 || ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
    throw std::runtime_error("cannot listen on 127.0.0.1");
  port_ = ntohs(addr.sin_port);
}

TcpTestServer::~TcpTestServer() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void TcpTestServer::start() { thread_ = std::thread([this] { run(); }); }

void TcpTestServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void TcpTestServer::run() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    ++connections_;
    serve(fd);
    ::close(fd);
  }
}

bool TcpTestServer::next_frame(uint32_t& number) {
  if (drop_after_ == 0) {
    drop_after_ = -1;
    return false;
  }
  if (drop_after_ > 0) --drop_after_;
  std::this_thread::sleep_for(std::chrono::microseconds(1000000 / fps_));
  number = static_cast<uint32_t>(frames_++);
  return !stop_;
}

bool TcpTestServer::send_all(int fd, const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);  // a client that left must not SIGPIPE us
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

bool TcpTestServer::read_request(int fd, std::string& pending, std::string& request, int timeout_ms) {
  for (;;) {
    while (!pending.empty() && pending[0] == '$') {  // RTCP from the client: skip it
      if (pending.size() < 4) break;
      const size_t len = 4 + (static_cast<uint8_t>(pending[2]) << 8 | static_cast<uint8_t>(pending[3]));
      if (pending.size() < len) break;
      pending.erase(0, len);
    }
    const size_t end = pending.find("\r\n\r\n");
    if (!pending.empty() && pending[0] != '$' && end != std::string::npos) {
      request = pending.substr(0, end + 4);
      pending.erase(0, end + 4);
      return true;
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[2048];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return false;
    pending.append(buf, static_cast<size_t>(n));
  }
}

std::vector<uint8_t> TcpTestServer::jpeg_frame(uint32_t number, bool subsample_420) {
  const cv::Mat bgr = coded_frame(320, 240, number, cv::Scalar(30, 90, 210));
  tjhandle h = tjInitCompress();
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  tjCompress2(h, bgr.data, bgr.cols, static_cast<int>(bgr.step[0]), bgr.rows, TJPF_BGR, &buf, &size,
              subsample_420 ? TJSAMP_420 : TJSAMP_422, 85, 0);
  std::vector<uint8_t> out(buf, buf + size);
  tjFree(buf);
  tjDestroy(h);
  return out;
}

// ---- HTTP MJPEG -------------------------------------------------------------------

void MjpegHttpServer::serve(int fd) {
  std::string pending, request;
  if (!read_request(fd, pending, request, 2000)) return;
  if (!send_all(fd, "HTTP/1.0 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=frame\r\n"
                    "Cache-Control: no-cache\r\nConnection: close\r\n\r\n"))
    return;
  uint32_t number;
  while (next_frame(number)) {
    const std::vector<uint8_t> jpeg = jpeg_frame(number, false);
    const std::string head = "--frame\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                             std::to_string(jpeg.size()) + "\r\n\r\n";
    if (!send_all(fd, head) || !send_all(fd, jpeg.data(), jpeg.size()) || !send_all(fd, "\r\n")) return;
  }
}

// ---- RTSP + RTP/JPEG -----------------------------------------------------------------

namespace {

std::string header_value(const std::string& request, const std::string& name) {
  const size_t at = request.find("\r\n" + name + ":");
  if (at == std::string::npos) return "";
  size_t start = at + name.size() + 3;
  while (start < request.size() && request[start] == ' ') ++start;
  return request.substr(start, request.find("\r\n", start) - start);
}

// The pieces RFC 2435 sends of a baseline JPEG: its two quantisation tables and the
// entropy-coded scan (the receiver rebuilds the headers with the standard Huffman tables,
// which libjpeg uses by default).
struct JpegParts {
  std::vector<uint8_t> tables;  // 64 luma + 64 chroma bytes, zigzag order as in DQT
  const uint8_t* scan = nullptr;
  size_t scan_size = 0;
};

bool split_jpeg(const std::vector<uint8_t>& j, JpegParts& out) {
  uint8_t q[2][64];
  bool have[2] = {false, false};
  size_t i = 2;
  while (i + 4 <= j.size() && j[i] == 0xFF) {
    const uint8_t marker = j[i + 1];
    const size_t len = static_cast<size_t>(j[i + 2]) << 8 | j[i + 3];
    if (marker == 0xDB) {  // DQT: one or more 8-bit tables
      for (size_t p = i + 4; p + 65 <= i + 2 + len; p += 65) {
        const int id = j[p] & 0x0F;
        if ((j[p] >> 4) != 0 || id > 1) return false;
        std::memcpy(q[id], &j[p + 1], 64);
        have[id] = true;
      }
    } else if (marker == 0xDA) {  // SOS: the scan runs to the EOI marker
      out.scan = &j[i + 2 + len];
      out.scan_size = j.size() - (i + 2 + len) - 2;
      out.tables.assign(q[0], q[0] + 64);
      out.tables.insert(out.tables.end(), q[1], q[1] + 64);
      return have[0] && have[1];
    } else if (marker == 0xDD) {
      return false;  // restart intervals would need RFC 2435 types 64+
    }
    i += 2 + len;
  }
  return false;
}

}  // namespace

void RtspJpegServer::serve(int fd) {
  std::string pending, request;
  const std::string session = "4b1d2c3e";
  while (read_request(fd, pending, request, 3000)) {
    const std::string method = request.substr(0, request.find(' '));
    const std::string cseq = "CSeq: " + header_value(request, "CSeq") + "\r\n";
    if (method == "OPTIONS") {
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "Public: OPTIONS, DESCRIBE, SETUP, PLAY, TEARDOWN, GET_PARAMETER\r\n\r\n");
    } else if (method == "DESCRIBE") {
      const std::string sdp =
          "v=0\r\no=- 1 1 IN IP4 127.0.0.1\r\ns=headcast test\r\nc=IN IP4 0.0.0.0\r\nt=0 0\r\n"
          "a=control:*\r\nm=video 0 RTP/AVP 26\r\na=rtpmap:26 JPEG/90000\r\na=control:track0\r\n";
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "Content-Base: rtsp://127.0.0.1:" + std::to_string(port()) +
                       "/live/\r\nContent-Type: application/sdp\r\nContent-Length: " + std::to_string(sdp.size()) +
                       "\r\n\r\n" + sdp);
    } else if (method == "SETUP") {
      if (header_value(request, "Transport").find("TCP") == std::string::npos) {
        send_all(fd, "RTSP/1.0 461 Unsupported Transport\r\n" + cseq + "\r\n");  // clients then try TCP
        continue;
      }
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "Transport: RTP/AVP/TCP;unicast;interleaved=0-1\r\nSession: " +
                       session + ";timeout=60\r\n\r\n");
    } else if (method == "PLAY") {
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "Session: " + session + "\r\nRange: npt=0.000-\r\n\r\n");
      if (!stream(fd, pending)) return;
    } else if (method == "TEARDOWN") {
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "\r\n");
      return;
    } else {
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "\r\n");  // GET_PARAMETER keep-alive and the rest
    }
  }
}

bool RtspJpegServer::stream(int fd, std::string& pending) {
  uint16_t seq = 0;
  uint32_t number;
  while (next_frame(number)) {
    // Answer keep-alives and notice TEARDOWN between frames.
    std::string request;
    if (read_request(fd, pending, request, 0)) {
      const std::string cseq = "CSeq: " + header_value(request, "CSeq") + "\r\n";
      send_all(fd, "RTSP/1.0 200 OK\r\n" + cseq + "\r\n");
      if (request.rfind("TEARDOWN", 0) == 0) return false;
    }
    const std::vector<uint8_t> jpeg = jpeg_frame(number, true);  // RFC 2435 type 1 = 4:2:0
    JpegParts parts;
    if (!split_jpeg(jpeg, parts)) return false;
    const uint32_t timestamp = number * (90000 / static_cast<uint32_t>(fps_));
    for (size_t offset = 0; offset < parts.scan_size;) {
      std::vector<uint8_t> p = {0x80, 26, static_cast<uint8_t>(seq >> 8), static_cast<uint8_t>(seq), 0, 0, 0, 0,
                                0x12, 0x34, 0x56, 0x78};
      ++seq;
      for (int b = 0; b < 4; ++b) p[4 + b] = static_cast<uint8_t>(timestamp >> (24 - 8 * b));
      // JPEG header: type-specific, 24-bit fragment offset, type 1, Q 255 (tables in-band), size / 8.
      const uint8_t jpeg_header[8] = {0, static_cast<uint8_t>(offset >> 16), static_cast<uint8_t>(offset >> 8),
                                      static_cast<uint8_t>(offset), 1, 255, 320 / 8, 240 / 8};
      p.insert(p.end(), jpeg_header, jpeg_header + 8);
      if (offset == 0) {
        const uint8_t qheader[4] = {0, 0, 0, 128};
        p.insert(p.end(), qheader, qheader + 4);
        p.insert(p.end(), parts.tables.begin(), parts.tables.end());
      }
      const size_t chunk = std::min<size_t>(1200, parts.scan_size - offset);
      p.insert(p.end(), parts.scan + offset, parts.scan + offset + chunk);
      offset += chunk;
      if (offset == parts.scan_size) p[1] |= 0x80;  // marker bit: last packet of the frame
      const uint8_t interleaved[4] = {'$', 0, static_cast<uint8_t>(p.size() >> 8), static_cast<uint8_t>(p.size())};
      if (!send_all(fd, interleaved, 4) || !send_all(fd, p.data(), p.size())) return false;
    }
  }
  return false;
}

}  // namespace headcast::capture::testing
