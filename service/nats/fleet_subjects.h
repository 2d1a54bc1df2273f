#pragma once
// The fleet's NATS layout, shared by the kiosk (writer) and the relays (readers).
//
//   stream HEADCAST_<kiosk>, subjects headcast.<kiosk>.>, max 1 message per subject:
//     headcast.<kiosk>.auth                         "sha256:<hex>" of the kiosk's bearer token, or
//     "none" headcast.<kiosk>.<session>.info               v1::SessionInfo
//     headcast.<kiosk>.<session>.status             v1::AvatarUpdate { status }
//     headcast.<kiosk>.<session>.topology           v1::AvatarUpdate { topology }
//     headcast.<kiosk>.<session>.mesh               v1::AvatarUpdate { mesh } (INT16_DELTA)
//     headcast.<kiosk>.<session>.texture.<material> v1::AvatarUpdate { texture } (whole: offset 0,
//     last) headcast.<kiosk>.<session>.pose               v1::Pose
//   Latest-wins per subject, as the daemon's slots: a late joiner reads one message per
//   subject and has the full current state of every kept session.
//
//   object store bucket <bucket> (stream OBJ_<bucket>, the layout of NATS's own object
//   store, so `nats object get <bucket> <kiosk>/<session>.glb` reads it):
//     object "<kiosk>/<session>.glb": the finished avatar with its 53 morph targets.
#include <string>

namespace headcast::fleet {

inline std::string kiosk_stream(const std::string& kiosk) { return "HEADCAST_" + kiosk; }
inline std::string kiosk_subjects(const std::string& kiosk) { return "headcast." + kiosk + ".>"; }
inline std::string auth_subject(const std::string& kiosk) { return "headcast." + kiosk + ".auth"; }
inline std::string session_subject(const std::string& kiosk, const std::string& session,
                                   const std::string& what) {
  return "headcast." + kiosk + "." + session + "." + what;
}
inline std::string glb_object_name(const std::string& kiosk, const std::string& session) {
  return kiosk + "/" + session + ".glb";
}

constexpr const char* kDefaultGlbBucket = "headcast-glb";

}  // namespace headcast::fleet
