#pragma once
// Defaults that headcastd's options (daemon_config.h) and the parts they configure
// (pipeline.h, push_frame_filter.h, headcast_service.h) start from, written once. (The
// shape method's is kDefaultShapeMethod, core/shape/shape_methods.h.)
#include <cstddef>

namespace headcast::service {

// A face absent this long ends the session.
constexpr double kDefaultGoneTimeoutS = 2.0;
// The largest pushed frame, in bytes: a 1080p JPEG is ~0.5 MB.
constexpr size_t kDefaultMaxPushFrameBytes = 2 << 20;

}  // namespace headcast::service
