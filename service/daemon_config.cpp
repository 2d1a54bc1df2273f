#include "service/daemon_config.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.h"
#include "core/common/paths.h"
#include "core/shape/shape_methods.h"

namespace headcast::service {
namespace {

template <typename T>
void take(const nlohmann::json& j, const char* key, T& out, const std::string& path) {
  try {
    out = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw Error("config '" + path + "': '" + key + "' has the wrong type");
  }
}

}  // namespace

void DaemonConfig::merge_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read the config file '" + path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error("config '" + path + "' is not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error("config '" + path + "' must be a JSON object");
  for (const auto& [key, value] : j.items()) {
    (void)value;
    if (key == "source") take(j, "source", source, path);
    else if (key == "listen") take(j, "listen", listen, path);
    else if (key == "db") take(j, "db", db, path);
    else if (key == "out_dir") take(j, "out_dir", out_dir, path);
    else if (key == "token_file") take(j, "token_file", token_file, path);
    else if (key == "tls_cert") take(j, "tls_cert", tls_cert, path);
    else if (key == "tls_key") take(j, "tls_key", tls_key, path);
    else if (key == "landmark_model") take(j, "landmark_model", landmark_model, path);
    else if (key == "gone_timeout_s") take(j, "gone_timeout_s", gone_timeout_s, path);
    else if (key == "max_push_frame_bytes") take(j, "max_push_frame_bytes", max_push_frame_bytes, path);
    else if (key == "max_push_fps") take(j, "max_push_fps", max_push_fps, path);
    else if (key == "texture_size") take(j, "texture_size", texture_size, path);
    else if (key == "method") take(j, "method", method, path);
    else if (key == "max_frame_pixels")
      take(j, "max_frame_pixels", max_frame_pixels, path);
    else if (key == "out_max_files")
      take(j, "out_max_files", out_max_files, path);
    else if (key == "out_max_bytes")
      take(j, "out_max_bytes", out_max_bytes, path);
    else if (key == "max_subscribers_per_peer")
      take(j, "max_subscribers_per_peer", max_subscribers_per_peer, path);
    else if (key == "max_get_avatar_per_peer")
      take(j, "max_get_avatar_per_peer", max_get_avatar_per_peer, path);
    else if (key == "max_push_streams_per_peer")
      take(j, "max_push_streams_per_peer", max_push_streams_per_peer, path);
    else if (key == "reflection")
      take(j, "reflection", reflection, path);
    else if (key == "metrics")
      take(j, "metrics", metrics, path);
    else throw Error("config '" + path + "': unknown key '" + key + "'");
  }
}

void DaemonConfig::check() const {
  if (tls_cert.empty() != tls_key.empty()) throw Error("--tls-cert and --tls-key go together");
  if (!(gone_timeout_s > 0)) throw Error("gone_timeout_s must be positive");
  if (!(max_push_fps > 0)) throw Error("max_push_fps must be positive");
  if (max_push_frame_bytes == 0) throw Error("max_push_frame_bytes must be positive");
  if (texture_size < 0 || (texture_size > 0 && texture_size < 64)) throw Error("texture_size must be 0 or at least 64");
  if (max_frame_pixels < 64 * 64) throw Error("max_frame_pixels must be at least 4096 (64x64)");
  if (max_subscribers_per_peer < 0 || max_get_avatar_per_peer < 0 || max_push_streams_per_peer < 0)
    throw Error("the per-peer stream limits must be 0 (no limit) or positive");
  parse_shape_method(method);  // throws naming the valid ones
}

std::string default_source() { return "file:" + data_path("samples/head_turn.avi") + "?realtime=1&loop=1"; }

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read the token file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  const auto first = t.find_first_not_of(" \t\r\n");
  const auto last = t.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) throw Error("the token file '" + path + "' is empty");
  return t.substr(first, last - first + 1);
}

}  // namespace headcast::service
