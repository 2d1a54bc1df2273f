#pragma once
// Splits a frame-source URI into scheme, target and parameters, and reads the parameters
// with range checks so that every mistake becomes one clear headcast::Error sentence.
//
//   v4l2:PATH[?k=v&...]     PATH is a device node (/dev/video0) or a bare index (0)
//   file:PATH[?k=v&...]     also file:///abs/path; a string without scheme is file:
//   images:DIR[?k=v&...]
//   http://..., https://..., rtsp://..., rtsps://...   passed to FFmpeg untouched (their
//                           query belongs to the server, so it is not parsed here)
#include <initializer_list>
#include <map>
#include <set>
#include <string>

namespace headcast::capture {

struct SourceUri {
  std::string text;    // the URI as given, for messages
  std::string scheme;  // lower case: v4l2, file, images, http, https, rtsp, rtsps
  std::string target;  // device path, file or directory path, or the whole network URL
  std::map<std::string, std::string> params;
};

// Throws headcast::Error when the URI has no target, an unknown scheme, or a parameter
// that is empty, repeated or not of the form key=value.
SourceUri parse_source_uri(const std::string& uri);

// Typed access to SourceUri::params. Each getter marks its key as known; finish() then
// rejects any key nobody asked for, so a typo ("fsp=30") is an error, not silently ignored.
class UriParams {
 public:
  explicit UriParams(const SourceUri& uri) : uri_(uri) {}
  int get_int(const std::string& key, int fallback, int min, int max);
  bool has(const std::string& key) const { return uri_.params.count(key) != 0; }
  bool get_bool(const std::string& key, bool fallback);
  std::string get_choice(const std::string& key, const std::string& fallback,
                         std::initializer_list<const char*> choices);
  void finish() const;

 private:
  [[noreturn]] void fail(const std::string& why) const;
  const SourceUri& uri_;
  std::set<std::string> known_;
};

}  // namespace headcast::capture
