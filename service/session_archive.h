#pragma once
// The end of a session: its latest version is final. The archive writes it to --out-dir as
// <session>.glb (AvatarStore: atomically, retried in the background while the disk fails)
// and marks the session's record finished or discarded, so that operators and subscribers
// see how it ended. The record itself lives in AvatarHub, the one place sessions are kept.
#include <string>

#include "service/avatar_hub.h"
#include "service/avatar_store.h"

namespace headcast {
class FaceModel;
}

namespace headcast::service {

class SessionArchive {
 public:
  // Keeps references to the model (for the GLB), the hub and the stats.
  SessionArchive(const FaceModel& model, AvatarHub& hub, AvatarStoreConfig store,
                 DaemonStats& stats);

  // The session ended: its latest version goes to disk (if --out-dir), its record says so.
  void finish(const std::string& session);
  // The operator reset the session: nothing is written. Returns the record (null if the
  // hub no longer has it); a session already discarded is left as it is.
  SessionPtr discard(const std::string& session);
  // Failed writes get one last try (AvatarStore::stop).
  void stop() { store_.stop(); }

 private:
  const FaceModel& model_;
  AvatarHub& hub_;
  DaemonStats& stats_;
  AvatarStore store_;
};

}  // namespace headcast::service
