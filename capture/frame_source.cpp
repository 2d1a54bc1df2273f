#include "capture/frame_source.h"

#include "capture/media_readers.h"
#include "capture/playback_source.h"
#include "capture/source_uri.h"
#include "capture/stream_source.h"
#include "capture/v4l2_source.h"

namespace headcast::capture {

std::unique_ptr<FrameSource> open_frame_source(const std::string& text,
                                               const DecodeLimits& limits) {
  const SourceUri uri = parse_source_uri(text);
  if (uri.scheme == "v4l2") {
    V4l2Options o = v4l2_options_from_uri(uri);
    o.decode = limits;
    return std::make_unique<V4l2Source>(o);
  }

  if (uri.scheme == "file" || uri.scheme == "images") {
    UriParams p(uri);
    PlaybackOptions o;
    o.loop = p.get_bool("loop", false);
    // Seconds of empty (black) frames after each pass of a loop (see PlaybackOptions).
    o.loop_gap_s = p.get_int("loop_gap", 0, 0, 3600);
    std::unique_ptr<FrameReader> reader;
    if (uri.scheme == "file") {
      o.realtime = p.get_bool("realtime", true);
      const int fps = p.get_int("fps", 0, 1, 1000);  // overrides the container's rate
      p.finish();
      reader = std::make_unique<VideoFileReader>(uri.target, fps, limits);
    } else {
      // Stills have no rate of their own: with fps they are paced like a camera, without
      // it they come as fast as they are read (timestamps then assume 30 fps).
      o.realtime = p.has("fps");
      const int fps = p.get_int("fps", 30, 1, 1000);
      p.finish();
      reader = std::make_unique<ImageDirReader>(uri.target, fps, limits);
    }
    return std::make_unique<PlaybackSource>(std::move(reader), o);
  }

  StreamOptions o;  // http, https, rtsp, rtsps
  o.url = uri.target;
  o.limits = limits;
  return std::make_unique<StreamSource>(o);
}

}  // namespace headcast::capture
