#include "service/http/http_request.h"

#include <algorithm>
#include <cctype>

namespace headcast::service::http {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

ParseError bad(int status, std::string message) { return {status, std::move(message)}; }

}  // namespace

std::string HttpRequest::header(const std::string& lower_name) const {
  auto it = headers.find(lower_name);
  return it == headers.end() ? "" : it->second;
}

bool url_decode(const std::string& in, std::string& out) {
  out.clear();
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '+') {
      out += ' ';
    } else if (in[i] == '%') {
      if (i + 2 >= in.size()) return false;
      const int hi = hex_value(in[i + 1]), lo = hex_value(in[i + 2]);
      if (hi < 0 || lo < 0) return false;
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += in[i];
    }
  }
  return true;
}

ParseError parse_request_head(const std::string& head, HttpRequest& out) {
  if (head.size() > kMaxRequestHead)
    return bad(431,
               "the request head is larger than " + std::to_string(kMaxRequestHead) + " bytes");
  const size_t line_end = head.find("\r\n");
  if (line_end == std::string::npos) return bad(400, "the request line does not end in CRLF");
  const std::string line = head.substr(0, line_end);
  const size_t sp1 = line.find(' ');
  const size_t sp2 = sp1 == std::string::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string::npos || line.find(' ', sp2 + 1) != std::string::npos)
    return bad(400, "the request line is not 'METHOD TARGET HTTP/1.1'");
  out.method = line.substr(0, sp1);
  out.target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string version = line.substr(sp2 + 1);
  if (out.method.empty() || !std::all_of(out.method.begin(), out.method.end(),
                                         [](char c) { return c >= 'A' && c <= 'Z'; }))
    return bad(400, "the method is not an HTTP method");
  if (version != "HTTP/1.1" && version != "HTTP/1.0")
    return bad(505, "only HTTP/1.1 and HTTP/1.0 are spoken here");
  if (out.target.empty() || out.target[0] != '/')
    return bad(400, "the target must be a path starting with '/'");
  if (out.target.size() > 4096) return bad(414, "the target is longer than 4096 characters");
  const size_t q = out.target.find('?');
  if (!url_decode(out.target.substr(0, q), out.path))
    return bad(400, "the path has a malformed %-escape");
  if (out.path.find('\0') != std::string::npos) return bad(400, "the path has a NUL byte");
  if (q != std::string::npos) {
    const std::string query = out.target.substr(q + 1);
    size_t start = 0;
    while (start <= query.size()) {
      size_t amp = query.find('&', start);
      if (amp == std::string::npos) amp = query.size();
      const std::string pair = query.substr(start, amp - start);
      if (!pair.empty()) {
        const size_t eq = pair.find('=');
        std::string key, value;
        if (!url_decode(pair.substr(0, eq), key) ||
            !url_decode(eq == std::string::npos ? "" : pair.substr(eq + 1), value))
          return bad(400, "the query has a malformed %-escape");
        out.query[key] = value;
      }
      start = amp + 1;
    }
  }
  size_t pos = line_end + 2;
  while (pos < head.size()) {
    const size_t end = head.find("\r\n", pos);
    if (end == std::string::npos) return bad(400, "a header line does not end in CRLF");
    if (end == pos) break;  // the blank line
    const std::string h = head.substr(pos, end - pos);
    const size_t colon = h.find(':');
    if (colon == std::string::npos || colon == 0 || h[0] == ' ' || h[0] == '\t')
      return bad(400, "a header line is not 'Name: value'");
    std::string name = h.substr(0, colon);
    for (char& c : name) {
      if (c == ' ' || c == '\t') return bad(400, "a header name has white space");
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    const std::string value = trim(h.substr(colon + 1));
    auto [it, fresh] = out.headers.emplace(name, value);
    if (!fresh) it->second += ", " + value;
    pos = end + 2;
  }
  if (version == "HTTP/1.1" && out.header("host").empty())
    return bad(400, "an HTTP/1.1 request needs a Host header");
  return {};
}

}  // namespace headcast::service::http
