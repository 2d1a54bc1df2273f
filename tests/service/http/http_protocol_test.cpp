// The browser server's protocol pieces against fixed references: RFC 6455's own examples
// (the handshake's accept key, section 1.3; the masked "Hello" frame, section 5.7) and
// hand-written requests, including the malformed ones a browser we do not control may send.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "service/http/connection.h"
#include "service/http/http_request.h"
#include "service/http/web_api.h"
#include "service/http/websocket.h"

namespace headcast::service::http {
namespace {

TEST(WebSocket, AcceptKeyIsTheRfcExample) {
  EXPECT_EQ(websocket_accept_key("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
}

TEST(WebSocket, ServerFramesHaveTheRfcLayout) {
  EXPECT_EQ(encode_frame(Opcode::kText, "Hello"), std::string("\x81\x05Hello", 7));
  const std::string mid = encode_frame(Opcode::kBinary, std::string(256, 'x'));
  EXPECT_EQ(mid.substr(0, 4), std::string("\x82\x7e\x01\x00", 4));  // 16-bit length
  const std::string big = encode_frame(Opcode::kBinary, std::string(65536, 'x'));
  EXPECT_EQ(big.substr(0, 10), std::string("\x82\x7f\x00\x00\x00\x00\x00\x01\x00\x00", 10));
  EXPECT_EQ(close_payload(4016, "wrong token"), std::string("\x0f\xb0wrong token", 13));
}

// A socket pair: what the test writes on one end, a Connection reads on the other.
struct Pair {
  int fds[2];
  std::unique_ptr<Connection> server;
  Pair() {
    EXPECT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
    server = std::make_unique<Connection>(fds[0], nullptr, "test");
  }
  ~Pair() { close(fds[1]); }
  void client_sends(const std::string& bytes) {
    ASSERT_EQ(write(fds[1], bytes.data(), bytes.size()), ssize_t(bytes.size()));
  }
  std::string client_reads(size_t n) {
    std::string s(n, '\0');
    size_t got = 0;
    while (got < n) {
      const ssize_t r = read(fds[1], s.data() + got, n - got);
      if (r <= 0) break;
      got += static_cast<size_t>(r);
    }
    s.resize(got);
    return s;
  }
};

TEST(WebSocket, ReadsTheRfcMaskedHello) {
  Pair p;
  p.client_sends(std::string("\x81\x85\x37\xfa\x21\x3d\x7f\x9f\x4d\x51\x58", 11));
  WsMessage m;
  std::string error;
  ASSERT_EQ(read_message(*p.server, 1024, m, error), ReadResult::kMessage) << error;
  EXPECT_EQ(m.op, Opcode::kText);
  EXPECT_EQ(m.payload, "Hello");
}

TEST(WebSocket, JoinsFragmentsAndAnswersPingsOnTheWay) {
  Pair p;
  // RFC 6455 5.7: "Hel" then "lo" unmasked there; masked with a zero key here.
  p.client_sends(std::string("\x01\x83\0\0\0\0Hel", 9));
  p.client_sends(std::string("\x89\x82\0\0\0\0hi", 8));  // a ping between the fragments
  p.client_sends(std::string("\x80\x82\0\0\0\0lo", 8));
  WsMessage m;
  std::string error;
  ASSERT_EQ(read_message(*p.server, 1024, m, error), ReadResult::kMessage) << error;
  EXPECT_EQ(m.payload, "Hello");
  EXPECT_EQ(p.client_reads(4), std::string("\x8a\x02hi", 4));  // the pong echoes the ping
}

TEST(WebSocket, RefusesUnmaskedOversizedAndReservedFrames) {
  std::string error;
  WsMessage m;
  {
    Pair p;
    p.client_sends(std::string("\x82\x02hi", 4));
    EXPECT_EQ(read_message(*p.server, 1024, m, error), ReadResult::kProtocolError);
    EXPECT_NE(error.find("not masked"), std::string::npos);
  }
  {
    Pair p;
    p.client_sends(std::string("\x82\xfe\x04\x01\0\0\0\0", 8));  // 1025 bytes announced
    EXPECT_EQ(read_message(*p.server, 1024, m, error), ReadResult::kTooLarge);
  }
  {
    Pair p;
    p.client_sends(std::string("\xc2\x80\0\0\0\0", 6));  // RSV1 without an extension
    EXPECT_EQ(read_message(*p.server, 1024, m, error), ReadResult::kProtocolError);
  }
  {
    Pair p;
    p.client_sends(std::string("\x88\x82\0\0\0\0\x03\xe8", 8));  // close 1000
    EXPECT_EQ(read_message(*p.server, 1024, m, error), ReadResult::kClosed);
    EXPECT_EQ(p.client_reads(4), std::string("\x88\x02\x03\xe8", 4));  // answered
  }
}

TEST(WebSocket, TokenComesFromTheBearerSubprotocol) {
  std::string token;
  // base64url("s3cr+t/?") = "czNjcit0Lz8" (no padding: '=' is not allowed in a subprotocol).
  ASSERT_TRUE(token_from_subprotocols("headcast.v1, bearer.czNjcit0Lz8", token));
  EXPECT_EQ(token, "s3cr+t/?");
  EXPECT_FALSE(token_from_subprotocols("headcast.v1", token));
  EXPECT_FALSE(token_from_subprotocols("bearer.not*base64", token));
}

TEST(HttpRequest, ParsesPathQueryAndHeaders) {
  HttpRequest r;
  const ParseError e = parse_request_head(
      "GET /viewer?session=2026%2D1&x=a+b HTTP/1.1\r\nHost: k\r\nUpgrade: websocket\r\nX-A: "
      "1\r\nx-a: 2\r\n\r\n",
      r);
  ASSERT_EQ(e.status, 0) << e.message;
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.path, "/viewer");
  EXPECT_EQ(r.query.at("session"), "2026-1");
  EXPECT_EQ(r.query.at("x"), "a b");
  EXPECT_EQ(r.header("upgrade"), "websocket");
  EXPECT_EQ(r.header("x-a"), "1, 2");
}

TEST(HttpRequest, MalformedRequestsGetAStatusAndAReason) {
  struct Case {
    const char* head;
    int status;
    const char* says;
  } cases[] = {
      {"GET / HTTP/1.1\r\n\r\n", 400, "Host"},
      {"GET /\r\nHost: k\r\n\r\n", 400, "request line"},
      {"get / HTTP/1.1\r\nHost: k\r\n\r\n", 400, "method"},
      {"GET / HTTP/2.0\r\nHost: k\r\n\r\n", 505, "HTTP/1.1"},
      {"GET x HTTP/1.1\r\nHost: k\r\n\r\n", 400, "starting with '/'"},
      {"GET /%zz HTTP/1.1\r\nHost: k\r\n\r\n", 400, "%-escape"},
      {"GET /a%2 HTTP/1.1\r\nHost: k\r\n\r\n", 400, "%-escape"},
      {"GET /?a=%4 HTTP/1.1\r\nHost: k\r\n\r\n", 400, "%-escape"},
      {"GET /%00 HTTP/1.1\r\nHost: k\r\n\r\n", 400, "NUL"},
      {"GET / HTTP/1.1\r\nHost k\r\n\r\n", 400, "Name: value"},
      {"GET / HTTP/1.1\r\nBad Name: k\r\n\r\n", 400, "white space"},
  };
  for (const Case& c : cases) {
    HttpRequest r;
    const ParseError e = parse_request_head(c.head, r);
    EXPECT_EQ(e.status, c.status) << c.head;
    EXPECT_NE(e.message.find(c.says), std::string::npos) << c.head << " -> " << e.message;
  }
  HttpRequest r;
  EXPECT_EQ(
      parse_request_head(
          "GET / HTTP/1.1\r\nHost: k\r\nX: " + std::string(kMaxRequestHead, 'a') + "\r\n\r\n", r)
          .status,
      431);
}

}  // namespace
}  // namespace headcast::service::http
