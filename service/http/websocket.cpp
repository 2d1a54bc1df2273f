#include "service/http/websocket.h"

#include <openssl/evp.h>
#include <openssl/sha.h>

namespace headcast::service::http {

std::string websocket_accept_key(const std::string& client_key) {
  const std::string text = client_key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";
  unsigned char digest[SHA_DIGEST_LENGTH];
  SHA1(reinterpret_cast<const unsigned char*>(text.data()), text.size(), digest);
  unsigned char b64[32];
  const int n = EVP_EncodeBlock(b64, digest, SHA_DIGEST_LENGTH);
  return std::string(reinterpret_cast<char*>(b64), static_cast<size_t>(n));
}

std::string encode_frame(Opcode op, const std::string& payload) {
  std::string f;
  f.reserve(payload.size() + 10);
  f += static_cast<char>(0x80 | static_cast<uint8_t>(op));
  const uint64_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(n);
  } else if (n <= 0xffff) {
    f += static_cast<char>(126);
    f += static_cast<char>(n >> 8);
    f += static_cast<char>(n & 0xff);
  } else {
    f += static_cast<char>(127);
    for (int s = 56; s >= 0; s -= 8) f += static_cast<char>((n >> s) & 0xff);
  }
  f += payload;
  return f;
}

std::string close_payload(uint16_t code, const std::string& reason) {
  std::string p;
  p += static_cast<char>(code >> 8);
  p += static_cast<char>(code & 0xff);
  // Control frames carry at most 125 bytes; do not cut a UTF-8 sequence in half.
  size_t n = std::min<size_t>(reason.size(), 123);
  while (n > 0 && n < reason.size() && (static_cast<uint8_t>(reason[n]) & 0xc0) == 0x80) --n;
  p.append(reason, 0, n);
  return p;
}

ReadResult read_message(Connection& c, size_t max_payload, WsMessage& out, std::string& error,
                        bool answer_close) {
  out.payload.clear();
  bool in_message = false;
  for (;;) {
    unsigned char h[2];
    if (!c.read_exact(reinterpret_cast<char*>(h), 2)) return ReadResult::kClosed;
    const bool fin = h[0] & 0x80;
    const auto op = static_cast<Opcode>(h[0] & 0x0f);
    if (h[0] & 0x70) {
      error = "reserved bits set (no extension was agreed)";
      return ReadResult::kProtocolError;
    }
    if (!(h[1] & 0x80)) {
      error = "a client frame is not masked";
      return ReadResult::kProtocolError;
    }
    uint64_t n = h[1] & 0x7f;
    if (n == 126 || n == 127) {
      unsigned char ext[8];
      const int k = n == 126 ? 2 : 8;
      if (!c.read_exact(reinterpret_cast<char*>(ext), k)) return ReadResult::kClosed;
      n = 0;
      for (int i = 0; i < k; ++i) n = (n << 8) | ext[i];
    }
    const bool control = static_cast<uint8_t>(op) >= 8;
    if (control && (n > 125 || !fin)) {
      error = "a control frame is fragmented or longer than 125 bytes";
      return ReadResult::kProtocolError;
    }
    if (!control && out.payload.size() + n > max_payload) {
      error = "a message is larger than " + std::to_string(max_payload) + " bytes";
      return ReadResult::kTooLarge;
    }
    unsigned char mask[4];
    if (!c.read_exact(reinterpret_cast<char*>(mask), 4)) return ReadResult::kClosed;
    std::string data(n, '\0');
    if (n > 0 && !c.read_exact(data.data(), n)) return ReadResult::kClosed;
    for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(data[i] ^ mask[i % 4]);
    switch (op) {
      case Opcode::kPing:
        if (!c.write_all(encode_frame(Opcode::kPong, data))) return ReadResult::kClosed;
        continue;
      case Opcode::kPong:
        continue;
      case Opcode::kClose:
        if (answer_close)
          c.write_all(encode_frame(Opcode::kClose, data.size() >= 2 ? data.substr(0, 2) : ""));
        return ReadResult::kClosed;
      case Opcode::kText:
      case Opcode::kBinary:
        if (in_message) {
          error = "a new message began before the last one ended";
          return ReadResult::kProtocolError;
        }
        in_message = true;
        out.op = op;
        break;
      case Opcode::kContinuation:
        if (!in_message) {
          error = "a continuation frame without a message";
          return ReadResult::kProtocolError;
        }
        break;
      default:
        error = "unknown opcode " + std::to_string(static_cast<int>(op));
        return ReadResult::kProtocolError;
    }
    out.payload += data;
    if (fin) return ReadResult::kMessage;
  }
}

bool base64url_decode(const std::string& in, std::string& out) {
  out.clear();
  uint32_t acc = 0;
  int bits = 0;
  size_t i = 0;
  for (; i < in.size() && in[i] != '='; ++i) {
    const char c = in[i];
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '-' || c == '+')
      v = 62;
    else if (c == '_' || c == '/')
      v = 63;
    else
      return false;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  for (; i < in.size(); ++i)
    if (in[i] != '=') return false;
  return bits < 6;  // a lone 6-bit group is not a whole byte
}

}  // namespace headcast::service::http
