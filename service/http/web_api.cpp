#include "service/http/web_api.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>

#include "service/headcast_service.h"
#include "service/http/connection.h"
#include "service/http/http_request.h"
#include "service/http/http_response.h"
#include "service/http/websocket.h"
#include "service/log.h"
#include "service/request_checks.h"
#include "service/session_messages.h"

namespace headcast::service::http {
namespace {

constexpr size_t kMaxMessage = size_t{16} << 20;  // as gRPC's smallest receive limit here
constexpr int kFirstMessageMs = 10000;            // a page sends its request at once

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has_token(const std::string& header, const std::string& word) {
  const std::string h = lower(header);
  size_t start = 0;
  while (start <= h.size()) {
    size_t comma = h.find(',', start);
    if (comma == std::string::npos) comma = h.size();
    std::string t = h.substr(start, comma - start);
    t.erase(0, t.find_first_not_of(" \t"));
    t.erase(t.find_last_not_of(" \t") + 1);
    if (t == word) return true;
    start = comma + 1;
  }
  return false;
}

int http_status(const grpc::Status& s) {
  switch (s.error_code()) {
    case grpc::StatusCode::OK:
      return 200;
    case grpc::StatusCode::INVALID_ARGUMENT:
      return 400;
    case grpc::StatusCode::UNAUTHENTICATED:
      return 401;
    case grpc::StatusCode::NOT_FOUND:
      return 404;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return 429;
    case grpc::StatusCode::UNAVAILABLE:
      return 503;
    default:
      return 500;
  }
}

// The GET calls take the token as gRPC does: "Authorization: Bearer <token>".
grpc::Status check_header_token(const HeadcastService& service, const HttpRequest& req) {
  auto it = req.headers.find("authorization");
  return service.check_token(it == req.headers.end() ? nullptr : &it->second);
}

// A WebSocket once upgraded: sends messages, watches for the client's close.
class Socket {
 public:
  explicit Socket(Connection& c) : c_(c) {}
  bool send(const std::string& bytes) {
    if (closed_ || !c_.write_all(encode_frame(Opcode::kBinary, bytes))) closed_ = true;
    return !closed_;
  }
  // Non-blocking: true once the client closed or the connection broke. A message the
  // client sends on a server-streaming call is read and ignored.
  bool gone() {
    while (!closed_ && c_.readable(0)) {
      WsMessage m;
      std::string error;
      if (read_message(c_, kMaxMessage, m, error) != ReadResult::kMessage) closed_ = true;
    }
    return closed_;
  }
  // Waits (polling `stopping`) for the next message; false at the end of the client's
  // stream, on a broken connection or on stop (why: close code and reason to send).
  bool next(WsMessage& m, const std::function<bool()>& stopping, int timeout_ms, uint16_t& code,
            std::string& why) {
    for (int waited = 0; !c_.readable(200); waited += 200) {
      if (stopping()) return code = 1001, why = "headcastd is shutting down", false;
      if (timeout_ms > 0 && waited >= timeout_ms)
        return code = 4004,
               why = "no request came within " + std::to_string(timeout_ms / 1000) + " s", false;
    }
    switch (read_message(c_, kMaxMessage, m, why)) {
      case ReadResult::kMessage:
        return true;
      case ReadResult::kClosed:
        closed_ = true;
        return false;
      case ReadResult::kTooLarge:
        code = 1009;
        return false;
      case ReadResult::kProtocolError:
        code = 1002;
        return false;
    }
    return false;
  }
  void close(uint16_t code, const std::string& reason) {
    if (closed_) return;
    c_.write_all(encode_frame(Opcode::kClose, close_payload(code, reason)));
    closed_ = true;
    // Wait (2 s at most) for the client's answering close, reading what it sent before:
    // closing the socket with unread data would reset the connection, and the page would
    // see "connection lost" (1006) instead of our code and reason.
    for (int waited = 0; waited < 2000;) {
      if (!c_.readable(200)) {
        waited += 200;
        continue;
      }
      WsMessage m;
      std::string error;
      if (read_message(c_, kMaxMessage, m, error, /*answer_close=*/false) != ReadResult::kMessage)
        break;
    }
  }
  void close(const grpc::Status& s) {
    close(s.ok() ? 1000 : static_cast<uint16_t>(4000 + s.error_code()), s.error_message());
  }

 private:
  Connection& c_;
  bool closed_ = false;
};

}  // namespace

bool token_from_subprotocols(const std::string& header, std::string& token) {
  size_t start = 0;
  while (start <= header.size()) {
    size_t comma = header.find(',', start);
    if (comma == std::string::npos) comma = header.size();
    std::string t = header.substr(start, comma - start);
    t.erase(0, t.find_first_not_of(" \t"));
    t.erase(t.find_last_not_of(" \t") + 1);
    if (t.rfind("bearer.", 0) == 0) return base64url_decode(t.substr(7), token);
    start = comma + 1;
  }
  return false;
}

WebApi::WebApi(HeadcastService& service, std::function<bool()> stopping)
    : service_(service), stopping_(std::move(stopping)) {}

bool WebApi::handle(Connection& c, const HttpRequest& req) {
  const std::string& p = req.path;
  if (p.rfind("/ws/", 0) == 0) {
    const std::string prefix = "/ws/headcast.v1.Headcast/";
    const std::string method = p.rfind(prefix, 0) == 0 ? p.substr(prefix.size()) : "";
    if (method != "Subscribe" && method != "WatchPose" && method != "PushFrames") {
      respond_error(
          c, 404,
          "no call '" + quote(p) +
              "' (WebSocket calls: /ws/headcast.v1.Headcast/Subscribe, WatchPose, PushFrames)");
      return true;
    }
    websocket(c, req, method);
    return true;
  }
  if (p.rfind("/api/", 0) != 0) return false;
  if (req.method != "GET") {
    respond_error(c, 405, "the API takes GET only");
    return true;
  }
  if (p == "/api/config") {
    const bool required = !service_.check_token(nullptr).ok();
    respond(c, 200, "application/json",
            std::string("{\"token_required\":") + (required ? "true" : "false") + "}\n");
  } else if (p == "/api/avatar.glb") {
    avatar_glb(c, req);
  } else if (p == "/api/slot.jpg") {
    slot_jpeg(c, req);
  } else {
    respond_error(c, 404,
                  "no API '" + quote(p) + "' (/api/config, /api/avatar.glb, /api/slot.jpg)");
  }
  return true;
}

void WebApi::websocket(Connection& c, const HttpRequest& req, const std::string& method) {
  const std::string key = req.header("sec-websocket-key");
  if (req.method != "GET" || !has_token(req.header("upgrade"), "websocket") ||
      !has_token(req.header("connection"), "upgrade")) {
    respond_error(c, 426,
                  "this is a WebSocket call: connect with a WebSocket (GET, Upgrade: websocket)");
    return;
  }
  if (req.header("sec-websocket-version") != "13") {
    respond(c, 426, "text/plain; charset=utf-8", "426: only WebSocket version 13 is spoken\n",
            "Sec-WebSocket-Version: 13\r\n");
    return;
  }
  std::string key_bytes;
  if (key.size() != 24 || !base64url_decode(key, key_bytes) || key_bytes.size() != 16) {
    respond_error(c, 400, "Sec-WebSocket-Key is not 16 bytes in base64");
    return;
  }
  const std::string protocols = req.header("sec-websocket-protocol");
  std::string head =
      "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Accept: " +
      websocket_accept_key(key) + "\r\n";
  if (has_token(protocols, "headcast.v1")) head += "Sec-WebSocket-Protocol: headcast.v1\r\n";
  if (!c.write_all(head + "\r\n")) return;
  Socket ws(c);
  // Refused after the upgrade, so that the page can read why (a failed handshake tells
  // the page nothing).
  std::string token;
  const bool offered = token_from_subprotocols(protocols, token);
  const std::string authorization = "Bearer " + token;
  if (grpc::Status s = service_.check_token(offered ? &authorization : nullptr); !s.ok()) {
    ws.close(s);
    return;
  }
  uint16_t code = 1000;
  std::string why;
  WsMessage first;
  auto cancelled = [&] { return stopping_() || ws.gone(); };
  try {
    grpc::Status status;
    if (method == "Subscribe") {
      v1::SubscribeRequest r;
      if (!ws.next(first, stopping_, kFirstMessageMs, code, why)) return ws.close(code, why);
      if (!r.ParseFromString(first.payload))
        return ws.close(4003, "the first message is not a SubscribeRequest");
      status = service_.subscribe_stream(r, c.peer(), cancelled, [&](const v1::AvatarUpdate& u) {
        return ws.send(u.SerializeAsString());
      });
    } else if (method == "WatchPose") {
      v1::WatchPoseRequest r;
      if (!ws.next(first, stopping_, kFirstMessageMs, code, why)) return ws.close(code, why);
      if (!r.ParseFromString(first.payload))
        return ws.close(4003, "the first message is not a WatchPoseRequest");
      const auto q = req.query.find("camera");
      const bool camera = q != req.query.end() && q->second == "1";
      const std::vector<int> jpeg_params = {cv::IMWRITE_JPEG_QUALITY, 75};
      status = service_.watch_pose_stream(c.peer(), cancelled, [&](const PoseSample& p) {
        v1::Pose m;
        fill_pose(p, &m);
        // Encoded here, on this page's own thread: a kiosk that falls behind costs
        // skipped frames in its own slot, never time on the tracking thread.
        if (camera && !p.image.empty()) {
          std::vector<uint8_t> jpeg;
          if (cv::imencode(".jpg", p.image, jpeg, jpeg_params))
            m.set_frame_jpeg(jpeg.data(), jpeg.size());
        }
        return ws.send(m.SerializeAsString());
      });
    } else {
      bool bad_message = false;
      status = service_.push_frames_stream(
          c.peer(),
          [&](v1::PushedFrame& f) {
            WsMessage m;
            if (!ws.next(m, stopping_, 0, code, why)) return false;
            if (!f.ParseFromString(m.payload)) return bad_message = true, false;
            return true;
          },
          [&](const v1::FrameAck& a) { return ws.send(a.SerializeAsString()); });
      if (bad_message) return ws.close(4003, "a message is not a PushedFrame");
      if (code != 1000) return ws.close(code, why);
    }
    ws.close(status);
  } catch (...) {
    service_.error_boundary().report("http websocket", std::current_exception());
    ws.close(1011, "internal error (logged by headcastd); the daemon goes on");
  }
}

void WebApi::avatar_glb(Connection& c, const HttpRequest& req) {
  if (grpc::Status s = check_header_token(service_, req); !s.ok()) {
    respond_error(c, 401, s.error_message());
    return;
  }
  v1::GetAvatarRequest r;
  if (auto it = req.query.find("session"); it != req.query.end()) r.set_session_id(it->second);
  bool started = false;
  const grpc::Status s = service_.get_avatar_stream(
      r, c.peer(), [&] { return stopping_(); },
      [&](const v1::AvatarChunk& chunk) {
        if (!started) {
          started = true;
          const std::string head =
              "HTTP/1.1 200 OK\r\nContent-Type: model/gltf-binary\r\nContent-Length: " +
              std::to_string(chunk.total_size()) +
              "\r\nContent-Disposition: attachment; filename=\"" + chunk.session_id() +
              ".glb\"\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
          if (!c.write_all(head)) return false;
        }
        return c.write_all(chunk.data());
      });
  if (!started)
    respond_error(c, s.ok() ? 404 : http_status(s), s.ok() ? "no avatar" : s.error_message());
}

void WebApi::slot_jpeg(Connection& c, const HttpRequest& req) {
  if (grpc::Status s = check_header_token(service_, req); !s.ok()) {
    respond_error(c, 401, s.error_message());
    return;
  }
  const auto sid = req.query.find("session");
  const auto slot = req.query.find("slot");
  if (sid == req.query.end() || check_session_id(sid->second) != IdCheck::kOk) {
    respond_error(c, 400, "give ?session=ID (A-Z a-z 0-9 . _ -, at most 64 characters)");
    return;
  }
  if (slot == req.query.end() || slot->second.size() != 1 || slot->second[0] < '0' ||
      slot->second[0] > '2') {
    respond_error(c, 400, "give &slot=0 (frontal), 1 (left) or 2 (right)");
    return;
  }
  const SessionPtr view = service_.session(sid->second);
  if (!view) {
    respond_error(c, 404, "no session '" + quote(sid->second) + "'");
    return;
  }
  const cv::Mat& thumb = view->slots[slot->second[0] - '0'].thumbnail;
  std::vector<uint8_t> jpeg;
  if (thumb.empty() || !cv::imencode(".jpg", thumb, jpeg)) {
    respond_error(c, 404, "that slot is not filled yet");
    return;
  }
  respond(c, 200, "image/jpeg", std::string(jpeg.begin(), jpeg.end()));
}

}  // namespace headcast::service::http
