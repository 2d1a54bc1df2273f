#include "service/daemon_config.h"

#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>

#include "core/common/error.h"
#include "core/common/paths.h"
#include "core/landmarks/landmarker.h"
#include "core/shape/shape_methods.h"

namespace headcast::service {
namespace {

// A whole-number setting takes a JSON integer that fits it. nlohmann converts a float or an
// out-of-range integer with a plain cast, which is undefined for 1e41 into a uint64_t
// (fuzz_config found it), so the kind and the range are checked here first.
template <typename T>
void take_whole_number(const nlohmann::json& value, T& out, const std::string& where) {
  if (!value.is_number_integer()) throw Error(where + " must be a whole number");
  using Limits = std::numeric_limits<T>;
  if (value.is_number_unsigned()) {
    const auto v = value.get<uint64_t>();
    if (v > static_cast<uint64_t>(Limits::max()))
      throw Error(where + " is too large (at most " + std::to_string(Limits::max()) + ")");
    out = static_cast<T>(v);
    return;
  }
  const auto v = value.get<int64_t>();  // nlohmann stores non-negative integers as unsigned
  if (v < 0 && !Limits::is_signed) throw Error(where + " must not be negative");
  if (Limits::is_signed && v < static_cast<int64_t>(Limits::min()))
    throw Error(where + " is too small (at least " + std::to_string(Limits::min()) + ")");
  out = static_cast<T>(v);
}

template <typename T>
void take(const nlohmann::json& value, const std::string& key, T& out, const std::string& path) {
  const std::string where = "config '" + path + "': '" + key + "'";
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    take_whole_number(value, out, where);
  } else {
    try {
      out = value.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw Error(where + " has the wrong type");
    }
  }
}

// Config keys of an earlier release, still read so that existing files keep working.
const DaemonOption* renamed_key(const std::string& key) {
  if (key != "gone_timeout_s") return nullptr;
  for (const DaemonOption& o : daemon_options())
    if (std::string(o.flag) == "gone-timeout") return &o;
  return nullptr;
}

std::string valid_keys() {
  std::string keys;
  for (const DaemonOption& o : daemon_options()) keys += (keys.empty() ? "" : ", ") + config_key(o);
  return keys;
}

}  // namespace

const std::vector<DaemonOption>& daemon_options() {
  using C = DaemonConfig;
  static const std::vector<DaemonOption> options = {
      {"source",
       "Camera URI: v4l2:/dev/video0, http://phone:8080/video, rtsp://..., file:clip.mp4?loop=1, "
       "images:DIR (default: the bundled sample as a looping virtual camera)",
       &C::source},
      {"listen", "gRPC address, host:port (port 0 picks one)", &C::listen},
      {"method",
       "Shape method: mean, regions, fit, regions-fit, robust-fit, dense-fit or photo-fit "
       "(docs/EVALUATION.md); mean, "
       "regions and regions-fit load the head database (--db)",
       &C::method},
      {"db",
       "Head database cache (default: $HEADCAST_DB or data/cache/heads-217.hcdb, built there if "
       "missing); a --db that does not exist is an error unless --build-db",
       &C::db},
      {"build-db", "Build the --db file if it does not exist (~5 s, 79 MB)", &C::build_db},
      {"out-dir", "Write each finished avatar here as <session>.glb (checked for writing at start)",
       &C::out_dir},
      {"token-file", "Require 'authorization: Bearer <token>' with this file's token",
       &C::token_file},
      {"tls-cert", "PEM certificate chain (with --tls-key; scripts/make-cert.sh makes one)",
       &C::tls_cert},
      {"tls-key", "PEM private key", &C::tls_key},
      {"landmark-model",
       "dlib 68-point shape predictor file (default: $HEADCAST_LANDMARK_MODEL or Debian's)",
       &C::landmark_model},
      {"landmarker", landmarker_help(), &C::landmarker},
      {"focal",
       "Camera focal length in pixels, for the head pose and the fit (0: the frame width, i.e. a "
       "53 degree horizontal field of view; width / (2 tan(hfov / 2)) from the camera's spec)",
       &C::focal_px},
      {"gone-timeout", "Seconds without a face that end a session", &C::gone_timeout_s},
      {"give-up-after",
       "Exit (code 1) when the camera delivered no frame for this many seconds (0: retry forever)",
       &C::give_up_after_s},
      {"max-push-frame-bytes", "Largest JPEG PushFrames accepts", &C::max_push_frame_bytes},
      {"max-push-fps", "Highest PushFrames frame rate", &C::max_push_fps},
      {"texture-size", "Face texture size in texels (0: no textures)", &C::texture_size},
      {"reconstruction-nice",
       "How much nicer than the camera path the reconstruction thread runs, 0-19 (0: the same)",
       &C::reconstruction_nice},
      {"search-stride",
       "With no face in view for a second, detect on every Nth frame only (1: every frame; an "
       "empty booth then spends 1/N of the detector's time)",
       &C::search_stride},
      // Hostile input, faults and load (docs/OPERATIONS.md).
      {"max-frame-pixels",
       "Largest frame (width x height) from any source; larger ones are refused from their header",
       &C::max_frame_pixels},
      {"out-max-files", "Keep at most this many avatars in --out-dir (0: all)", &C::out_max_files},
      {"out-max-bytes", "Keep at most this many bytes of avatars in --out-dir (0: all)",
       &C::out_max_bytes},
      {"max-subscribers-per-peer", "Concurrent Subscribe streams per host (0: no limit)",
       &C::max_subscribers_per_peer},
      {"max-get-avatar-per-peer", "Concurrent GetAvatar calls per host (0: no limit)",
       &C::max_get_avatar_per_peer},
      {"max-push-streams-per-peer", "Concurrent PushFrames streams per host (0: no limit)",
       &C::max_push_streams_per_peer},
      {"max-avatar-transfers",
       "GetAvatar calls sending at once, over all hosts; the rest wait (0: no limit)",
       &C::max_avatar_transfers},
      {"reflection", "Serve gRPC server reflection (off by default)", &C::reflection},
      {"metrics", "Serve Prometheus metrics over plain HTTP at host:port (e.g. 127.0.0.1:9464)",
       &C::metrics},
      {"http",
       "Serve the browser pages (kiosk /, /viewer, /phone) and the API over WebSockets at "
       "host:port (e.g. 127.0.0.1:8080); HTTPS with --tls-cert/--tls-key",
       &C::http},
  };
  return options;
}

std::string config_key(const DaemonOption& option) {
  std::string key = option.flag;
  for (char& ch : key)
    if (ch == '-') ch = '_';
  return key;
}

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
  for (const auto& item : j.items()) {
    // Not a structured binding: C++17 lambdas cannot capture one (clang refuses).
    const std::string& key = item.key();
    const nlohmann::json& value = item.value();
    const DaemonOption* option = renamed_key(key);
    for (const DaemonOption& o : daemon_options())
      if (config_key(o) == key) option = &o;
    if (option == nullptr)
      throw Error("config '" + path + "': unknown key '" + key + "' (valid keys: " + valid_keys() +
                  ")");
    std::visit([&](auto member) { take(value, key, this->*member, path); }, option->field);
  }
}

void DaemonConfig::check() const {
  if (tls_cert.empty() != tls_key.empty()) throw Error("--tls-cert and --tls-key go together");
  if (!(gone_timeout_s > 0)) throw Error("--gone-timeout must be positive");
  if (!(focal_px >= 0) || focal_px > 1e6)
    throw Error("--focal must be 0 (the frame width) or a focal length in pixels");
  if (!(give_up_after_s >= 0)) throw Error("--give-up-after must be 0 (never) or positive");
  if (!(max_push_fps > 0)) throw Error("--max-push-fps must be positive");
  if (max_push_frame_bytes == 0) throw Error("--max-push-frame-bytes must be positive");
  if (texture_size < 0 || (texture_size > 0 && texture_size < 64))
    throw Error("--texture-size must be 0 or at least 64");
  if (reconstruction_nice < 0 || reconstruction_nice > 19)
    throw Error("--reconstruction-nice must be 0-19");
  if (search_stride < 1 || search_stride > 30) throw Error("--search-stride must be 1-30");
  if (max_frame_pixels < 64 * 64) throw Error("--max-frame-pixels must be at least 4096 (64x64)");
  if (max_subscribers_per_peer < 0 || max_get_avatar_per_peer < 0 || max_push_streams_per_peer < 0)
    throw Error("the per-peer stream limits must be 0 (no limit) or positive");
  if (max_avatar_transfers < 0)
    throw Error("--max-avatar-transfers must be 0 (no limit) or positive");
  parse_shape_method(method);  // throws naming the valid ones
  publish.check();
  parse_landmarker(landmarker);
}

std::string default_source() {
  return "file:" + data_path("samples/head_turn.avi") + "?realtime=1&loop=1&loop_gap=4";
}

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
