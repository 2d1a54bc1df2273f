#include "service/avatar_hub.h"

#include <algorithm>

#include "core/avatar/avatar_glb.h"

namespace headcast::service {

PublishedVersion::PublishedVersion(AvatarVersion avatar, const std::vector<float>& positions_m,
                                   const std::vector<float>& base_m, int64_t ready_unix_us)
    : avatar_(std::move(avatar)), ready_unix_us_(ready_unix_us) {
  // All three now (a few ms): subscribers of every kind then only copy bytes.
  for (wire::Encoding e : {wire::Encoding::kFloat32, wire::Encoding::kInt16, wire::Encoding::kInt16Delta})
    encoded_[static_cast<int>(e) - 1] = wire::encode_positions(positions_m, base_m, e);
}

std::shared_ptr<const std::vector<uint8_t>> PublishedVersion::glb(const FaceModel& model) const {
  std::lock_guard<std::mutex> lock(glb_mutex_);
  if (!glb_) glb_ = std::make_shared<const std::vector<uint8_t>>(encode_avatar_glb(model, avatar_));
  return glb_;
}

void PublishedVersion::release_glb() const {
  std::lock_guard<std::mutex> lock(glb_mutex_);
  glb_.reset();
}

SessionPtr AvatarHub::update(const std::string& id, const std::function<void(SessionView&)>& change,
                             bool create) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(sessions_.begin(), sessions_.end(), [&](const SessionPtr& s) { return s->id == id; });
  if (it == sessions_.end() && !create) return nullptr;
  SessionView next = it == sessions_.end() ? SessionView{} : **it;
  next.id = id;
  change(next);
  auto view = std::make_shared<const SessionView>(std::move(next));
  store_and_send_locked(view);
  return view;
}

void AvatarHub::store_and_send_locked(SessionPtr view) {
  auto it = std::find_if(sessions_.begin(), sessions_.end(), [&](const SessionPtr& s) { return s->id == view->id; });
  if (it != sessions_.end()) {
    const SessionPtr& old = *it;
    if (view->version && old->version && view->version != old->version) ++stats_.versions_published;
    if (view->version && !old->version) ++stats_.versions_published;
    *it = view;
  } else {
    if (view->version) ++stats_.versions_published;
    sessions_.push_back(view);
    while (sessions_.size() > keep_finished_ + 1 && sessions_.front()->state != SessionState::kLive)
      sessions_.pop_front();
  }
  for (const Subscriber& s : subscribers_)
    if (s->put(view)) ++stats_.versions_skipped;
}

void AvatarHub::publish_pose(const PoseSample& pose) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const PoseWatcher& w : pose_watchers_) w->put(pose);
}

AvatarHub::Subscriber AvatarHub::subscribe() {
  auto s = std::make_shared<LatestSlot<SessionPtr>>();
  std::lock_guard<std::mutex> lock(mutex_);
  if (shut_down_) {
    s->close();
    return s;
  }
  if (!sessions_.empty()) s->put(sessions_.back());
  subscribers_.push_back(s);
  ++stats_.subscribers;
  return s;
}

void AvatarHub::unsubscribe(const Subscriber& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const size_t before = subscribers_.size();
  subscribers_.remove(s);
  if (subscribers_.size() < before) --stats_.subscribers;
}

AvatarHub::PoseWatcher AvatarHub::watch_pose() {
  auto w = std::make_shared<LatestSlot<PoseSample>>();
  std::lock_guard<std::mutex> lock(mutex_);
  if (shut_down_) w->close();
  else pose_watchers_.push_back(w);
  return w;
}

void AvatarHub::unwatch_pose(const PoseWatcher& w) {
  std::lock_guard<std::mutex> lock(mutex_);
  pose_watchers_.remove(w);
}

SessionPtr AvatarHub::find(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const SessionPtr& s : sessions_)
    if (s->id == id) return s;
  return nullptr;
}

SessionPtr AvatarHub::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sessions_.empty() ? nullptr : sessions_.back();
}

std::vector<SessionPtr> AvatarHub::sessions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {sessions_.begin(), sessions_.end()};
}

void AvatarHub::shutdown() {
  std::lock_guard<std::mutex> lock(mutex_);
  shut_down_ = true;
  for (const Subscriber& s : subscribers_) s->close();
  for (const PoseWatcher& w : pose_watchers_) w->close();
}

}  // namespace headcast::service
