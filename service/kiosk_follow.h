#pragma once
// What a subscriber that follows the kiosk (no session id) is sent when its slot wakes.
//
// A session that ends is still finishing its avatar (the final version, then its file)
// when the next person's session starts, and the two wake the subscriber in turn.
// Switching to whichever woke it last re-sent each session's status and topology on every
// switch, and a client saw one session start several times. The follower instead shows
// the session on screen to its end, then the newest one, and never goes back to an older
// session: each session is sent once, from its first message to its end.
#include <string>
#include <vector>

#include "service/avatar_hub.h"

namespace headcast::service {

class KioskFollow {
 public:
  // The views to send, in order, for a wake by `woke`. `sessions`: the hub's records,
  // oldest first (AvatarHub::sessions()), taken after the wake.
  std::vector<SessionPtr> on_wake(const SessionPtr& woke, const std::vector<SessionPtr>& sessions);

  // The session on screen; empty before the first wake.
  const std::string& following() const { return following_; }

 private:
  void show(const SessionPtr& view, std::vector<SessionPtr>& out);

  std::string following_;
  bool end_sent_ = false;  // the followed session's end (finished, discarded) went out
};

}  // namespace headcast::service
