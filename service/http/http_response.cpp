#include "service/http/http_response.h"

namespace headcast::service::http {

const char* status_text(int status) {
  switch (status) {
    case 101:
      return "Switching Protocols";
    case 200:
      return "OK";
    case 204:
      return "No Content";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 414:
      return "URI Too Long";
    case 426:
      return "Upgrade Required";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
    default:
      return "Error";
  }
}

bool respond(Connection& c, int status, const std::string& type, const std::string& body,
             const std::string& extra_headers) {
  std::string head =
      "HTTP/1.1 " + std::to_string(status) + " " + status_text(status) +
      "\r\nContent-Type: " + type + "\r\nContent-Length: " + std::to_string(body.size()) +
      "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n" +
      extra_headers + "\r\n";
  return c.write_all(head) && c.write_all(body);
}

bool respond_error(Connection& c, int status, const std::string& message) {
  return respond(c, status, "text/plain; charset=utf-8",
                 std::to_string(status) + " " + status_text(status) + ": " + message + "\n");
}

}  // namespace headcast::service::http
