#pragma once
// Whole HTTP/1.1 responses (every one ends its connection: pages make few requests, and
// "Connection: close" keeps each connection's thread to one request or one stream).
#include <string>

#include "service/http/connection.h"

namespace headcast::service::http {

const char* status_text(int status);
// Writes status line, headers (extra: complete lines, each ending in CRLF) and body.
bool respond(Connection& c, int status, const std::string& type, const std::string& body,
             const std::string& extra_headers = "");
// A plain-text error: "<status> <text>: <message>\n".
bool respond_error(Connection& c, int status, const std::string& message);

}  // namespace headcast::service::http
