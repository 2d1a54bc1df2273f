#include "capture/source_uri.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>

#include "core/common/error.h"

namespace headcast::capture {
namespace {

[[noreturn]] void bad(const std::string& uri, const std::string& why) {
  throw Error("Bad video source '" + uri + "': " + why + ".");
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// RFC 3986 scheme: a letter, then letters, digits, '+', '-', '.'. A path like
// "./a:b.mp4" or "/x/y" never matches, so plain paths stay plain paths.
size_t scheme_length(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return 0;
  for (size_t i = 1; i < s.size(); ++i) {
    const unsigned char c = s[i];
    if (c == ':') return i;
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return 0;
  }
  return 0;
}

void parse_query(const std::string& uri, const std::string& query, SourceUri& out) {
  size_t start = 0;
  while (start <= query.size()) {
    const size_t amp = std::min(query.find('&', start), query.size());
    const std::string item = query.substr(start, amp - start);
    const size_t eq = item.find('=');
    if (item.empty()) bad(uri, "empty parameter (stray '&' or '?')");
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      bad(uri, "parameter '" + item + "' is not of the form key=value");
    const std::string key = lower(item.substr(0, eq));
    if (!out.params.emplace(key, item.substr(eq + 1)).second)
      bad(uri, "parameter '" + key + "' is given twice");
    start = amp + 1;
  }
}

}  // namespace

SourceUri parse_source_uri(const std::string& uri) {
  SourceUri out;
  out.text = uri;
  if (uri.empty()) bad(uri, "it is empty");
  const size_t n = scheme_length(uri);
  out.scheme = n ? lower(uri.substr(0, n)) : "file";
  std::string rest = n ? uri.substr(n + 1) : uri;

  if (out.scheme == "http" || out.scheme == "https" || out.scheme == "rtsp" ||
      out.scheme == "rtsps") {
    if (rest.rfind("//", 0) != 0 || rest.size() == 2 || rest[2] == '/' || rest[2] == '?')
      bad(uri, "a " + out.scheme + " URL needs a host, as in " + out.scheme + "://192.168.1.20:8080/video");
    out.target = out.scheme + ":" + rest;  // scheme in lower case; FFmpeg wants that
    return out;
  }
  if (out.scheme != "v4l2" && out.scheme != "file" && out.scheme != "images")
    bad(uri, "unknown scheme '" + out.scheme +
                 "' (use v4l2:, http://, rtsp://, file: or images:, or a plain file path)");

  const size_t q = rest.find('?');
  if (q != std::string::npos) {
    parse_query(uri, rest.substr(q + 1), out);
    rest.resize(q);
  }
  // file:///abs and v4l2:///dev/video0 carry an empty authority; any other host is remote.
  if (rest.rfind("//", 0) == 0) {
    if (rest.size() < 3 || rest[2] != '/')
      bad(uri, "only local paths are supported after " + out.scheme + ":// (write " +
                   out.scheme + ":///absolute/path)");
    rest.erase(0, 2);
  }
  if (rest.empty()) bad(uri, "no path is given");
  if (out.scheme == "v4l2" && std::all_of(rest.begin(), rest.end(), ::isdigit))
    rest = "/dev/video" + rest;
  out.target = rest;
  return out;
}

void UriParams::fail(const std::string& why) const { bad(uri_.text, why); }

int UriParams::get_int(const std::string& key, int fallback, int min, int max) {
  known_.insert(key);
  const auto it = uri_.params.find(key);
  if (it == uri_.params.end()) return fallback;
  const std::string& v = it->second;
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(v.c_str(), &end, 10);
  if (errno != 0 || end == v.c_str() || *end != '\0' || value < min || value > max)
    fail(key + " must be a whole number from " + std::to_string(min) + " to " +
         std::to_string(max) + ", not '" + v + "'");
  return static_cast<int>(value);
}

bool UriParams::get_bool(const std::string& key, bool fallback) {
  known_.insert(key);
  const auto it = uri_.params.find(key);
  if (it == uri_.params.end()) return fallback;
  const std::string v = lower(it->second);
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  fail(key + " must be 0 or 1, not '" + it->second + "'");
}

std::string UriParams::get_choice(const std::string& key, const std::string& fallback,
                                  std::initializer_list<const char*> choices) {
  known_.insert(key);
  const auto it = uri_.params.find(key);
  if (it == uri_.params.end()) return fallback;
  const std::string v = lower(it->second);
  std::string list;
  for (const char* c : choices) {
    if (v == c) return v;
    list += (list.empty() ? "" : " or ") + std::string(c);
  }
  fail(key + " must be " + list + ", not '" + it->second + "'");
}

void UriParams::finish() const {
  for (const auto& [key, value] : uri_.params) {
    if (known_.count(key)) continue;
    std::string list;
    for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
    fail("unknown parameter '" + key + "' for " + uri_.scheme + ": (known: " + list + ")");
  }
}

}  // namespace headcast::capture
