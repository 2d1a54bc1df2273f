#pragma once
// The headcast.v1 calls for browsers, over WebSockets: one socket per call at
// /ws/headcast.v1.Headcast/<Method>, each message one binary frame holding the same
// protobuf message the gRPC call carries:
//   Subscribe   client: SubscribeRequest, then nothing   server: AvatarUpdate ...
//   WatchPose   client: WatchPoseRequest                 server: Pose ...  (?camera=1: with
//               Pose.frame_jpeg, the kiosk page's camera view)
//   PushFrames  client: PushedFrame ...                  server: FrameAck per frame
// The call ends with a close frame: 1000 for OK, else 4000 + the gRPC status code and its
// message as the reason (4016 UNAUTHENTICATED "wrong token").
// The token (with --token-file) comes as the WebSocket subprotocol
// "bearer.<base64url(token)>" beside "headcast.v1" (a browser cannot set headers on a
// WebSocket), or as "Authorization: Bearer <token>" on plain GETs:
//   GET /api/config                    {"token_required": bool} (no token needed)
//   GET /api/avatar.glb[?session=ID]   GetAvatar's bytes, one GLB
//   GET /api/slot.jpg?session=ID&slot=0|1|2  the slot's frame (frontal, left, right), 160 px
// Every call goes through HeadcastService's own code (check_token, subscribe_stream, ...).
#include <functional>
#include <string>

namespace headcast::service {
class HeadcastService;
}

namespace headcast::service::http {

class Connection;
struct HttpRequest;

class WebApi {
 public:
  // stopping: true once the server shuts down (streams then end with 1001).
  WebApi(HeadcastService& service, std::function<bool()> stopping);
  // True if the request was for the API (answered); false: not an API path.
  bool handle(Connection& c, const HttpRequest& req);

 private:
  void websocket(Connection& c, const HttpRequest& req, const std::string& method);
  void avatar_glb(Connection& c, const HttpRequest& req);
  void slot_jpeg(Connection& c, const HttpRequest& req);

  HeadcastService& service_;
  std::function<bool()> stopping_;
};

// The token a browser offered in Sec-WebSocket-Protocol ("headcast.v1, bearer.<b64url>"):
// true and the decoded token if there was one.
bool token_from_subprotocols(const std::string& header, std::string& token);

}  // namespace headcast::service::http
