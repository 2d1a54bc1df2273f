#pragma once
// The head of an HTTP/1.1 request from a browser we do not control: parsed with limits,
// and every way it can be wrong answered with a status and a sentence, never a crash.
#include <map>
#include <string>

namespace headcast::service::http {

constexpr size_t kMaxRequestHead = 16 * 1024;

struct HttpRequest {
  std::string method, target, path;            // target = path + "?" + query, as sent
  std::map<std::string, std::string> query;    // decoded (%XX and '+')
  std::map<std::string, std::string> headers;  // names lower-cased; repeated ones joined with ", "
  // The header's value, or "" when absent.
  std::string header(const std::string& lower_name) const;
};

struct ParseError {
  int status = 0;  // 0: no error; otherwise 400, 414, 431, 501, 505
  std::string message;
};

// `head` is everything up to and including the blank line ("\r\n\r\n").
ParseError parse_request_head(const std::string& head, HttpRequest& out);

// "%41b+c" -> "Ab c"; false on a malformed escape.
bool url_decode(const std::string& in, std::string& out);

}  // namespace headcast::service::http
