#pragma once
// SessionView / PoseSample -> headcast.v1 messages.
#include "headcast/v1/headcast.pb.h"
#include "service/avatar_hub.h"

namespace headcast::service {

void fill_pose(const PoseSample& p, v1::Pose* out);
void fill_status(const SessionView& s, v1::SessionStatus* out);
void fill_info(const SessionView& s, v1::SessionInfo* out);

}  // namespace headcast::service
