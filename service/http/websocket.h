#pragma once
// RFC 6455 WebSocket, the server's side: the handshake's accept key (SHA-1 via OpenSSL),
// frames out (unmasked) and in (masked, as browsers must send them), with a size limit.
// Each headcast.v1 message travels as one binary message.
#include <cstdint>
#include <string>

#include "service/http/connection.h"

namespace headcast::service::http {

// Sec-WebSocket-Accept for a Sec-WebSocket-Key (RFC 6455 section 4.2.2).
std::string websocket_accept_key(const std::string& client_key);

enum class Opcode : uint8_t {
  kContinuation = 0,
  kText = 1,
  kBinary = 2,
  kClose = 8,
  kPing = 9,
  kPong = 10
};

// One complete server frame (FIN set, no mask).
std::string encode_frame(Opcode op, const std::string& payload);
// A close frame's payload: the 2-byte code, then the reason (cut to fit 123 bytes).
std::string close_payload(uint16_t code, const std::string& reason);

struct WsMessage {
  Opcode op = Opcode::kBinary;  // kText or kBinary (control frames are handled inside)
  std::string payload;
};

enum class ReadResult { kMessage, kClosed, kTooLarge, kProtocolError };

// Reads the next data message, answering pings and a close on the way. kClosed: the peer
// closed (answered) or the connection ended; kTooLarge / kProtocolError: the caller sends
// a close (1009 / 1002) and ends. `error` says what was wrong.
// answer_close false: after the server's own close, the client's close is its answer.
ReadResult read_message(Connection& c, size_t max_payload, WsMessage& out, std::string& error,
                        bool answer_close = true);

// Base64 (RFC 4648 section 5, URL-safe, with or without padding) -> bytes; false if not base64url.
bool base64url_decode(const std::string& in, std::string& out);

}  // namespace headcast::service::http
