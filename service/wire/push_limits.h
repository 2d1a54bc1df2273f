#pragma once
// PushFrames' limits as the daemon announces them in the call's initial metadata, before
// the first frame: a client paces itself from its first frame (headcast push) instead of
// learning the rate from a refusal. Values are decimal text. Daemons before this send
// none; a client then falls back on the rate named in a refusal's ack.
namespace headcast::wire {

inline constexpr char kPushMaxFpsMetadata[] = "headcast-max-push-fps";
inline constexpr char kPushMaxFrameBytesMetadata[] = "headcast-max-push-frame-bytes";

}  // namespace headcast::wire
