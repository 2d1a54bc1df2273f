// headcastd --http over a raw socket, as a browser we do not control might speak to it:
// malformed requests get a status and a sentence and the daemon goes on serving; the
// WebSocket handshake answers RFC 6455's accept key; a missing token closes the call with
// 4016 and the reason; a first message that is not the call's request closes it with
// 4003; PushFrames answers a bad frame in band (INVALID_ARGUMENT) and goes on; Subscribe
// sends the session's AvatarUpdates as binary protobuf.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>

#include "e2e_support.h"
#include "headcast/v1/headcast.pb.h"
#include "service/daemon.h"

namespace headcast::e2e {
namespace {

const char* kToken = "br0wser-token";

class Raw {
 public:
  explicit Raw(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~Raw() { close(fd_); }
  void send_all(const std::string& s) {
    ASSERT_EQ(send(fd_, s.data(), s.size(), MSG_NOSIGNAL), ssize_t(s.size()));
  }
  // Reads until `n` bytes came, the peer closed, or 30 s passed.
  std::string read_n(size_t n) {
    std::string out;
    char buf[65536];
    while (out.size() < n) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 30000) <= 0) break;
      const ssize_t r = recv(fd_, buf, std::min(sizeof buf, n - out.size()), 0);
      if (r <= 0) break;
      out.append(buf, static_cast<size_t>(r));
    }
    return out;
  }
  std::string read_head() {
    std::string h;
    while (h.find("\r\n\r\n") == std::string::npos) {
      const std::string c = read_n(1);
      if (c.empty()) break;
      h += c;
    }
    return h;
  }
  std::string read_all() { return read_n(size_t{1} << 24); }
  // One client frame (masked, as a browser sends it).
  void send_frame(uint8_t op, const std::string& payload) {
    std::string f(1, static_cast<char>(0x80 | op));
    const char mask[4] = {0x11, 0x22, 0x33, 0x44};
    if (payload.size() < 126) {
      f += static_cast<char>(0x80 | payload.size());
    } else {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(payload.size() >> 8);
      f += static_cast<char>(payload.size() & 0xff);
    }
    f.append(mask, 4);
    for (size_t i = 0; i < payload.size(); ++i) f += static_cast<char>(payload[i] ^ mask[i % 4]);
    send_all(f);
  }
  // The next server frame: opcode and payload (opcode -1 when none came).
  std::pair<int, std::string> read_frame() {
    const std::string h = read_n(2);
    if (h.size() < 2) return {-1, ""};
    uint64_t n = static_cast<uint8_t>(h[1]) & 0x7f;
    if (n >= 126) {
      const std::string e = read_n(n == 126 ? 2 : 8);
      n = 0;
      for (const char c : e) n = (n << 8) | static_cast<uint8_t>(c);
    }
    return {static_cast<uint8_t>(h[0]) & 0x0f, read_n(n)};
  }

 private:
  int fd_;
};

std::string upgrade(const std::string& method, const std::string& protocols) {
  return "GET /ws/headcast.v1.Headcast/" + method +
         " HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
         "Sec-WebSocket-Protocol: " +
         protocols + "\r\n\r\n";
}

// base64url("br0wser-token") without padding.
const char* kTokenProtocols = "headcast.v1, bearer.YnIwd3Nlci10b2tlbg";

class HttpServer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string token_file = scratch_dir() + "/http-token";
    std::ofstream(token_file) << kToken << "\n";
    service::DaemonConfig c = test_config();
    c.token_file = token_file;
    c.http = "127.0.0.1:0";
    c.texture_size = 0;
    daemon_ = new service::Daemon(c);
  }
  static void TearDownTestSuite() { delete daemon_; }
  static int port() { return daemon_->http_port(); }
  static service::Daemon* daemon_;
};
service::Daemon* HttpServer::daemon_ = nullptr;

std::string status_line(const std::string& response) {
  return response.substr(0, response.find("\r\n"));
}

TEST_F(HttpServer, MalformedRequestsGetAStatusAndTheDaemonGoesOn) {
  struct Case {
    std::string request, status, says;
  } cases[] = {
      {"GARBAGE\r\n\r\n", "400", "request line"},
      {"GET / HTTP/1.1\r\n\r\n", "400", "Host"},
      {"GET /%zz HTTP/1.1\r\nHost: x\r\n\r\n", "400", "%-escape"},
      {"GET / HTTP/3\r\nHost: x\r\n\r\n", "505", "HTTP/1.1"},
      {"GET /assets/../../etc/passwd HTTP/1.1\r\nHost: x\r\n\r\n", "404", "no page"},
      {"GET /nothing HTTP/1.1\r\nHost: x\r\n\r\n", "404", "/viewer"},
      {"POST /api/config HTTP/1.1\r\nHost: x\r\n\r\n", "405", "GET"},
      {"GET /ws/headcast.v1.Headcast/Subscribe HTTP/1.1\r\nHost: x\r\n\r\n", "426", "WebSocket"},
      {"GET /ws/headcast.v1.Headcast/GetStats HTTP/1.1\r\nHost: x\r\n\r\n", "404", "Subscribe"},
      {"GET /api/slot.jpg?session=..%2F&slot=0 HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
           std::string(kToken) + "\r\n\r\n",
       "400", "session=ID"},
      {"GET / HTTP/1.1\r\nHost: x\r\nX: " + std::string(20000, 'a') + "\r\n\r\n", "431", "16384"},
  };
  for (const Case& c : cases) {
    Raw r(port());
    r.send_all(c.request);
    const std::string response = r.read_all();
    EXPECT_EQ(status_line(response).substr(9, 3), c.status) << c.request.substr(0, 60);
    EXPECT_NE(response.find(c.says), std::string::npos) << response;
  }
  Raw ok(port());
  ok.send_all("GET /api/config HTTP/1.1\r\nHost: x\r\n\r\n");
  const std::string response = ok.read_all();
  EXPECT_EQ(status_line(response), "HTTP/1.1 200 OK");
  EXPECT_NE(response.find("{\"token_required\":true}"), std::string::npos);
}

TEST_F(HttpServer, AWebSocketWithoutTheTokenIsClosedWith4016AndTheReason) {
  Raw r(port());
  r.send_all(upgrade("Subscribe", "headcast.v1"));
  const std::string head = r.read_head();
  EXPECT_EQ(status_line(head), "HTTP/1.1 101 Switching Protocols");
  EXPECT_NE(head.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=\r\n"), std::string::npos);
  EXPECT_NE(head.find("Sec-WebSocket-Protocol: headcast.v1\r\n"), std::string::npos);
  const auto [op, payload] = r.read_frame();
  ASSERT_EQ(op, 8) << "a close frame";
  ASSERT_GE(payload.size(), 2u);
  EXPECT_EQ((static_cast<uint8_t>(payload[0]) << 8) | static_cast<uint8_t>(payload[1]), 4016);
  EXPECT_NE(payload.find("missing"), std::string::npos) << payload;
}

TEST_F(HttpServer, AFirstMessageThatIsNotTheRequestCloses4003) {
  Raw r(port());
  r.send_all(upgrade("Subscribe", kTokenProtocols));
  ASSERT_EQ(status_line(r.read_head()), "HTTP/1.1 101 Switching Protocols");
  r.send_frame(2, std::string("\xff\xff\xff", 3));
  const auto [op, payload] = r.read_frame();
  ASSERT_EQ(op, 8);
  EXPECT_EQ((static_cast<uint8_t>(payload[0]) << 8) | static_cast<uint8_t>(payload[1]), 4003);
  EXPECT_NE(payload.find("SubscribeRequest"), std::string::npos) << payload;
}

TEST_F(HttpServer, PushFramesAnswersABadFrameInBandAndGoesOn) {
  Raw r(port());
  r.send_all(upgrade("PushFrames", kTokenProtocols));
  ASSERT_EQ(status_line(r.read_head()), "HTTP/1.1 101 Switching Protocols");
  for (uint64_t seq : {7, 8}) {
    v1::PushedFrame f;
    f.set_jpeg("this is not a JPEG");
    f.set_sequence(seq);
    r.send_frame(2, f.SerializeAsString());
    const auto [op, payload] = r.read_frame();
    ASSERT_EQ(op, 2) << "a binary FrameAck";
    v1::FrameAck ack;
    ASSERT_TRUE(ack.ParseFromString(payload));
    EXPECT_EQ(ack.sequence(), seq);
    EXPECT_EQ(ack.code(), 3) << ack.message();  // INVALID_ARGUMENT
  }
  r.send_frame(8, std::string("\x03\xe8", 2));  // close 1000
}

TEST_F(HttpServer, SubscribeSendsTheSessionsAvatarUpdates) {
  Raw r(port());
  r.send_all(upgrade("Subscribe", kTokenProtocols));
  ASSERT_EQ(status_line(r.read_head()), "HTTP/1.1 101 Switching Protocols");
  v1::SubscribeRequest req;
  req.set_encoding(v1::INT16_DELTA);
  r.send_frame(2, req.SerializeAsString());
  bool status = false, topology = false, mesh = false;
  for (int i = 0; i < 200 && !(status && topology && mesh); ++i) {
    const auto [op, payload] = r.read_frame();
    ASSERT_EQ(op, 2) << "binary AvatarUpdates until the test has what it needs";
    v1::AvatarUpdate u;
    ASSERT_TRUE(u.ParseFromString(payload));
    status |= u.has_status();
    topology |= u.has_topology() && u.topology().num_positions() > 0;
    mesh |= u.has_mesh() && u.mesh().encoding() == v1::INT16_DELTA && u.mesh().version() >= 1;
  }
  EXPECT_TRUE(status && topology && mesh);
  r.send_frame(8, std::string("\x03\xe8", 2));
}

}  // namespace
}  // namespace headcast::e2e
