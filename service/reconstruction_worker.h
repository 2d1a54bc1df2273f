#pragma once
// The reconstruction thread: session jobs in (JobBoard: at most one per session, the
// newest slot state wins), versions out (AvatarHub). One IncrementalAvatar per session.
//
// Its rule, in run_job(): a job first makes the new shape and publishes it at once; the
// texture of that shape (hundreds of ms) is made next only when no newer job is waiting,
// since a newer job brings other slots and so another shape. A session's last job
// (finish) makes every version it can: it is the avatar the person leaves with. Then the
// session goes to the archive (its GLB to disk).
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "core/avatar/avatar_topology.h"
#include "core/avatar/incremental_avatar.h"
#include "core/expression/live_expression.h"
#include "service/avatar_hub.h"
#include "service/error_boundary.h"
#include "service/job_board.h"
#include "service/session_archive.h"

namespace headcast::service {

struct ReconstructionConfig {
  ShapeMethod method = kDefaultShapeMethod;  // core/shape/shape_methods.h
  // Textures for each version; empty: untextured avatars.
  AvatarTextureFn texture;
  // How much nicer than the process the worker thread runs (Linux: nice is per thread;
  // the sum is capped at 19). On a kiosk's few cores a texture (100-500 ms of CPU) would
  // otherwise take its share from tracking and from the streams to the booth's screen,
  // and the live camera would stall while the avatar improves; 10 nicer, it mostly gets
  // what they leave. 0: as the process.
  int nice = 10;
};

class ReconstructionWorker {
 public:
  // A new shape of `session`, and the frontal frame it was made from (live expression
  // measures from them). Called on the worker thread.
  using NewShape = std::function<void(const std::string& session,
                                      std::shared_ptr<const std::vector<float>> vertices_cm,
                                      std::optional<LiveExpression::NeutralFrame> neutral)>;

  // Keeps references to everything it is given.
  ReconstructionWorker(const ShapeMethods& shape, const AvatarTopology& topology, AvatarHub& hub,
                       SessionArchive& archive, DaemonStats& stats, ReconstructionConfig config,
                       NewShape new_shape);
  ~ReconstructionWorker();  // stop()

  void start();
  // Returns once every job on the board is done (a finishing session is written).
  void stop();

  // Returns true if the job replaced a waiting one of the same session.
  bool submit(ReconstructionJob job) { return jobs_.put(std::move(job)); }

 private:
  void loop();
  void lower_priority();
  void run_job(ReconstructionJob& job);
  void publish(const ReconstructionJob& job, AvatarVersion version, bool new_mesh);

  const ShapeMethods& shape_;
  const AvatarTopology& topology_;
  AvatarHub& hub_;
  SessionArchive& archive_;
  DaemonStats& stats_;
  ReconstructionConfig config_;
  NewShape new_shape_;
  ErrorBoundary boundary_;

  JobBoard jobs_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  // The worker thread's session and its avatar (one at a time: jobs come in session order).
  std::string session_;
  std::unique_ptr<IncrementalAvatar> avatar_;
};

}  // namespace headcast::service
