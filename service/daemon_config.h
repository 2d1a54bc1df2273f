#pragma once
// headcastd's settings: defaults, then an optional JSON config file, then flags (each
// later one wins). Flags and config keys come from one table (daemon_options()), so the
// key of every flag is its name with '_' for '-', e.g.
//   {"source": "v4l2:/dev/video0", "listen": "0.0.0.0:50051", "out_dir": "/var/lib/headcast",
//    "token_file": "/etc/headcast/token", "gone_timeout": 3, "method": "robust-fit"}
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/landmarks/landmarker.h"
#include "core/shape/shape_methods.h"
#include "service/defaults.h"
#include "service/nats/publish_config.h"

namespace headcast::service {

struct DaemonConfig {
  std::string source;  // empty: default_source()
  std::string listen = "127.0.0.1:50051";
  std::string db;                 // empty: default_database_path() (built on first use)
  bool build_db = false;          // build a missing explicitly named db instead of failing
  std::string out_dir;            // empty: finished avatars only in memory
  std::string token_file;         // empty: no authentication
  std::string tls_cert, tls_key;  // both or neither
  std::string landmark_model;     // empty: dlib's default model
  std::string landmarker = landmarker_name(kDefaultLandmarker);  // core/landmarks/landmarker.h
  double gone_timeout_s = kDefaultGoneTimeoutS;  // a face absent this long ends the session
  double give_up_after_s = 0;  // no frame for this long: exit 1 (0: retry forever)
  size_t max_push_frame_bytes = kDefaultMaxPushFrameBytes;
  double max_push_fps = 60;
  int texture_size = 2048;  // face texture side; 0: untextured avatars
  // The camera's focal length in pixels for the head pose and the fit; 0: the frame width
  // (a 53 degree horizontal field of view), an assumption the log names as one.
  double focal_px = 0;
  int reconstruction_nice = 10;  // the reconstruction thread's nice, above the process's
  // With no face for a second, the tracker detects on every search_stride-th frame only
  // (TrackerParams::search_stride; 1: every frame).
  int search_stride = 3;
  std::string method = shape_method_name(kDefaultShapeMethod);  // shape method
  PublishConfig publish;  // --publish: the kiosk in a fleet (service/nats/)
  // Hostile input, faults and load (docs/OPERATIONS.md).
  uint64_t max_frame_pixels = uint64_t{4096} * 4096;  // every way in; refused from the header
  size_t out_max_files = 0;            // --out-dir keeps at most this many avatars (0: all)
  uint64_t out_max_bytes = 0;          // ... and at most this many bytes (0: no limit)
  int max_subscribers_per_peer = 200;  // concurrent Subscribe (and WatchPose) streams per host
  int max_get_avatar_per_peer = 4;     // concurrent GetAvatar calls per host
  int max_avatar_transfers = 8;        // GetAvatar calls sending at once, all hosts (0: no limit)
  int max_push_streams_per_peer = 2;   // concurrent PushFrames streams per host
  bool reflection = false;             // gRPC server reflection (off: it lists the API to anyone)
  std::string metrics;                 // host:port of the Prometheus endpoint; empty: off
  std::string http;                    // host:port of the browser pages (service/http/); empty: off

  // Merges the keys of a JSON object file over this. Throws headcast::Error naming the
  // file and the key on a missing file, bad JSON, an unknown key (listing the valid ones)
  // or a wrongly typed value.
  void merge_json_file(const std::string& path);
  // Throws Error on inconsistent settings (one of tls_cert/tls_key, bad numbers).
  void check() const;
};

// One setting as a flag (--gone-timeout) and as a config key (gone_timeout).
struct DaemonOption {
  const char* flag;  // without the leading "--"
  const char* help;
  std::variant<std::string DaemonConfig::*, double DaemonConfig::*, size_t DaemonConfig::*,
               int DaemonConfig::*, bool DaemonConfig::*>
      field;
};

// Every setting, in --help order. main() makes the flags from it, merge_json_file() the keys.
const std::vector<DaemonOption>& daemon_options();
// The config key of an option: its flag with '_' for '-'.
std::string config_key(const DaemonOption& option);

// The bundled sample video (data/samples/head_turn.avi: a rendered person who holds
// still, then turns to +-40 degrees) as a looping real-time virtual camera, with an empty
// room between loops long enough (4 s > the default gone timeout) for each pass to end as
// a finished session.
std::string default_source();

// The token in a token file (surrounding whitespace trimmed). Throws Error if it is
// unreadable or empty.
std::string read_token_file(const std::string& path);

}  // namespace headcast::service
