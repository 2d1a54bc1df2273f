#include "service/kiosk_follow.h"

namespace headcast::service {
namespace {

int rank_of(const std::vector<SessionPtr>& sessions, const std::string& id) {
  for (size_t i = 0; i < sessions.size(); ++i)
    if (sessions[i]->id == id) return static_cast<int>(i);
  return -1;
}

bool ended(const SessionView& v) { return v.state != SessionState::kLive; }

}  // namespace

void KioskFollow::show(const SessionPtr& view, std::vector<SessionPtr>& out) {
  if (view->id != following_) end_sent_ = false;
  following_ = view->id;
  end_sent_ = end_sent_ || ended(*view);
  out.push_back(view);
}

std::vector<SessionPtr> KioskFollow::on_wake(const SessionPtr& woke,
                                             const std::vector<SessionPtr>& sessions) {
  std::vector<SessionPtr> out;
  if (!woke) return out;
  const SessionPtr newest = sessions.empty() ? woke : sessions.back();
  const int now = following_.empty() ? -1 : rank_of(sessions, following_);
  const int next = rank_of(sessions, woke->id);
  if (now < 0) {
    // The first wake, or the followed session has left the records: the session that woke
    // us, unless it has ended and a newer one has begun.
    show(ended(*woke) && next >= 0 && newest->id != woke->id ? newest : woke, out);
    return out;
  }
  if (next < now) return out;  // a late change of an older session (or of one now gone)
  const SessionPtr& current = sessions[now];
  // The next person's session waits until this one's avatar is finished.
  if (next > now && !ended(*current)) return out;
  // Its news when it woke us; its end when the next one did and the end was not sent yet
  // (the slot keeps only the latest change, so the end may have been overtaken).
  if (next == now || !end_sent_) show(current, out);
  if (ended(*current) && newest->id != current->id) show(newest, out);
  return out;
}

}  // namespace headcast::service
